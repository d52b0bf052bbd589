#include "engine/therapy/movement_schedule.hpp"

#include <algorithm>
#include <atomic>
#include <optional>

#include "engine/therapy/intercept_plan.hpp"

namespace bead::engine {
namespace {

std::atomic<std::uint64_t> expansion_count{0};

// A plan that passed check_plan always builds; anything else falls back to a linear minimum jerk.
Trajectory build_or_line(const TrajectorySpec& spec) {
  auto path = Trajectory::build(spec);
  return path ? std::move(*path) : Trajectory::min_jerk(spec.from.p, spec.to.p, spec.duration_s);
}

TrajectorySpec reach_spec(const Exercise& e, const Eigen::Vector3d& from,
                          const Eigen::Vector3d& to) {
  TrajectorySpec spec;
  spec.from.p = from;
  spec.to.p = to;
  spec.duration_s = e.duration_s;
  // The active bead follows the patient along the path; its nominal pace is the linear map's.
  if (e.time_map.kind != TimeMapKind::progress) spec.time_map = e.time_map;
  return spec;
}

// The outbound path of an exercise's kind from `from` to `to` (returns are straight reaches,
// except over an obstacle, which is crossed again).
Trajectory outbound_path(const Exercise& e, const Eigen::Vector3d& from,
                         const Eigen::Vector3d& to) {
  TrajectorySpec spec = reach_spec(e, from, to);
  if (e.kind == ExerciseKind::up_and_over) {
    spec.kind = TrajectoryKind::up_and_over;
    spec.height_m = e.height_m;
  } else if (e.kind == ExerciseKind::superposition) {
    // Amirabdollahian eqs 16-18: each later part adds its own minimum-jerk displacement.
    TrajectorySpec first = spec;
    spec = TrajectorySpec{};
    spec.kind = TrajectoryKind::superposition;
    spec.components.push_back(first);
    Eigen::Vector3d at = to;
    for (const SuperpositionPart& part : e.parts) {
      TrajectorySpec c;
      c.from.p = at;
      c.to.p = at + part.displacement;
      c.duration_s = part.duration_s;
      c.start_s = part.start_s;
      spec.components.push_back(c);
      at = c.to.p;
    }
  }
  return build_or_line(spec);
}

void copy_settings(const Plan& plan, const Exercise& e, Movement& m) {
  static_cast<MovementSettings&>(m) = e;
  m.force_cap_n = std::min(e.force_cap_n, plan.force_cap_n);
}

}  // namespace

MovementSchedule MovementSchedule::from_plan(const Plan& plan, const RobotConfig& robot,
                                             std::size_t max_movements) {
  expansion_count.fetch_add(1, std::memory_order_relaxed);
  MovementSchedule schedule;
  if (!plan.exercises.empty()) schedule.home = plan.exercises.front().start;
  double t = 0.0;
  Eigen::Vector3d position = schedule.home;
  // False after a fork or a catch: only the session knows which target, or where. (An active
  // movement ends within its target radius: the session blends that last offset out.)
  bool position_known = true;
  auto add = [&](Movement m, const Eigen::Vector3d& end, bool end_known, double window_s) {
    m.index = static_cast<std::int32_t>(schedule.movements.size());
    m.starts_where_previous_ended = !position_known;
    t += m.rest_s;
    m.start_s = t;
    t += window_s;  // a guided hand settles within a few ticks
    m.end_s = t;
    schedule.movements.push_back(std::move(m));
    position = end;
    position_known = end_known;
  };
  auto movement = [&](const Exercise& e, int exercise, int rep, bool is_return) {
    Movement m;
    m.exercise_index = exercise;
    m.repetition = rep;
    m.is_return = is_return;
    m.kind = e.kind;
    m.mode = e.mode;
    copy_settings(plan, e, m);
    return m;
  };
  // Back to the exercise's start: over the obstacle again for an up-and-over.
  auto go_back = [&](const Exercise& e, int exercise, int rep) {
    Movement m = movement(e, exercise, rep, true);
    m.keeps_shape = e.kind == ExerciseKind::up_and_over;
    if (!m.keeps_shape) m.kind = ExerciseKind::point_to_point;
    m.path = m.keeps_shape ? outbound_path(e, position, e.start)
                           : build_or_line(reach_spec(e, position, e.start));
    const double d = m.path.duration_s();
    add(std::move(m), e.start, true, d);
  };
  // From the previous exercise's end to this one's start: the robot brings the arm there, in a
  // straight passive reach with the default guidance (the exercise's own may be too weak).
  auto transfer = [&](const Exercise& e, int exercise) {
    Movement m;
    m.exercise_index = exercise;
    m.is_return = true;
    m.is_transfer = true;
    m.rest_s = e.rest_s;
    m.force_cap_n = std::min(e.force_cap_n, plan.force_cap_n);
    TrajectorySpec spec;
    spec.from.p = position;
    spec.to.p = e.start;
    spec.duration_s = e.duration_s;
    m.path = build_or_line(spec);
    add(std::move(m), e.start, true, e.duration_s);
  };
  auto go_out = [&](const Exercise& e, int exercise, int rep, const Eigen::Vector3d& target) {
    Movement m = movement(e, exercise, rep, false);
    m.keeps_shape = e.kind == ExerciseKind::up_and_over || e.kind == ExerciseKind::superposition;
    m.path = outbound_path(e, position, target);
    const Eigen::Vector3d end = m.path.end();
    const double d = m.path.duration_s();
    add(std::move(m), end, true, d);
  };

  for (std::size_t i = 0; i < plan.exercises.size(); ++i) {
    const Exercise& e = plan.exercises[i];
    const int index = static_cast<int>(i);
    if (!position_known || (position - e.start).norm() > 1e-9) transfer(e, index);
    std::optional<InterceptPlan> meet;
    if (e.kind == ExerciseKind::intercept) {
      InterceptSearch search;
      search.window_s = e.duration_s;
      meet = plan_intercept(robot, e.start, e.launch, search);
    }
    for (int rep = 0; rep < e.repetitions && schedule.movements.size() <= max_movements; ++rep) {
      if (e.kind == ExerciseKind::fork) {
        Movement m = movement(e, index, rep, false);
        m.offered = e.targets;
        for (const Eigen::Vector3d& target : e.targets)
          m.offered_paths.push_back(build_or_line(reach_spec(e, e.start, target)));
        m.path = m.offered_paths.front();
        add(std::move(m), e.targets.front(), false, e.duration_s);
        if (e.return_to_start) go_back(e, index, rep);
      } else if (e.kind == ExerciseKind::intercept) {
        Movement m = movement(e, index, rep, false);
        m.has_ball = true;
        m.ball = e.launch;
        m.ball_window_s = e.duration_s;
        m.intercept_s = meet ? meet->t_s : e.duration_s;
        m.path = Trajectory::min_jerk(e.start, meet ? meet->point : e.start, m.intercept_s);
        const Eigen::Vector3d end = m.path.end();
        add(std::move(m), end, false, e.duration_s);
        if (e.return_to_start) go_back(e, index, rep);
      } else {
        for (const Eigen::Vector3d& target : e.targets) {
          go_out(e, index, rep, target);
          if (e.return_to_start) go_back(e, index, rep);
        }
      }
      if (!e.return_to_start && rep + 1 < e.repetitions) go_back(e, index, rep);
    }
  }
  schedule.duration_s = t;
  schedule.plan_trials = static_cast<std::int32_t>(schedule.movements.size());
  if (plan.start_at_trial > 0 && plan.start_at_trial < schedule.plan_trials)
    schedule.start_at(plan.start_at_trial);
  return schedule;
}

void MovementSchedule::start_at(std::int32_t trial) {
  // The hand starts where the trial's planned path does; times count from that trial's rest.
  const Movement& first = movements[static_cast<std::size_t>(trial)];
  const double shift = first.start_s - first.rest_s;
  home = first.path.start();
  movements.erase(movements.begin(), movements.begin() + trial);
  for (std::size_t i = 0; i < movements.size(); ++i) {
    Movement& m = movements[i];
    m.index = static_cast<std::int32_t>(i);
    m.start_s -= shift;
    m.end_s -= shift;
  }
  movements.front().starts_where_previous_ended = false;
  duration_s -= shift;
  first_trial = trial;
}

std::uint64_t MovementSchedule::expansions() {
  return expansion_count.load(std::memory_order_relaxed);
}

}  // namespace bead::engine
