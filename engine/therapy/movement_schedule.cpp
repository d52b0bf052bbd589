#include "engine/therapy/movement_schedule.hpp"

namespace bead::engine {

MovementSchedule MovementSchedule::from_plan(const Plan& plan) {
  MovementSchedule schedule;
  if (!plan.exercises.empty()) schedule.home = plan.exercises.front().start;
  double t = 0.0;
  Eigen::Vector3d position = schedule.home;
  auto add = [&](const Exercise& e, int exercise_index, int repetition, bool is_return,
                 const Eigen::Vector3d& to) {
    Movement m;
    m.index = static_cast<std::int32_t>(schedule.movements.size());
    m.exercise_index = exercise_index;
    m.repetition = repetition;
    m.is_return = is_return;
    t += e.rest_s;
    m.start_s = t;
    TrajectorySpec spec;
    spec.from.p = position;
    spec.to.p = to;
    spec.duration_s = e.duration_s;
    spec.time_map = e.time_map;
    // A plan from plan_from_json always builds; anything else falls back to the linear map.
    auto path = Trajectory::build(spec);
    m.path = path ? std::move(*path) : Trajectory::min_jerk(position, to, e.duration_s);
    t += e.duration_s;
    m.stiffness_n_per_m = e.stiffness_n_per_m;
    m.damping_ns_per_m = e.damping_ns_per_m;
    m.assistance = e.assistance;
    m.force_cap_n = e.force_cap_n;
    if (!schedule.movements.empty()) schedule.movements.back().end_s = m.start_s;
    schedule.movements.push_back(m);
    position = to;
  };
  for (std::size_t i = 0; i < plan.exercises.size(); ++i) {
    const Exercise& e = plan.exercises[i];
    const int index = static_cast<int>(i);
    // Moving from the previous exercise's end to this one's start is a movement of its own.
    if ((position - e.start).norm() > 1e-9) add(e, index, 0, true, e.start);
    for (int rep = 0; rep < e.repetitions; ++rep) {
      for (const Eigen::Vector3d& target : e.targets) {
        add(e, index, rep, false, target);
        if (e.return_to_start) add(e, index, rep, true, e.start);
      }
      if (!e.return_to_start && rep + 1 < e.repetitions) add(e, index, rep, true, e.start);
    }
  }
  // The last trial's window includes a settling rest, as every other trial's does.
  const double settle = plan.exercises.empty() ? 0.0 : plan.exercises.back().rest_s;
  t += settle;
  if (!schedule.movements.empty()) schedule.movements.back().end_s = t;
  schedule.duration_s = t;
  return schedule;
}

std::int32_t MovementSchedule::movement_at(double t_s, std::int32_t hint) const {
  std::int32_t i = hint < 0 ? 0 : hint;
  const auto n = static_cast<std::int32_t>(movements.size());
  while (i < n && t_s >= movements[static_cast<std::size_t>(i)].end_s) ++i;
  if (i >= n) return n;
  return t_s >= movements[static_cast<std::size_t>(i)].start_s ? i : i - 1;
}

}  // namespace bead::engine
