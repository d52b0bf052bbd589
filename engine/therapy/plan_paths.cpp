#include "engine/therapy/plan_paths.hpp"

#include <algorithm>
#include <cmath>
#include <optional>

#include "engine/core/number_text.hpp"
#include "engine/device/workspace.hpp"

namespace bead::engine {
namespace {

// Planned paths are checked against the workspace at samples this far apart (at least 100 and at
// most 1500 samples per path).
constexpr double kPathSampleStepS = 0.02;
constexpr int kMinPathSamples = 100;
constexpr int kMaxPathSamples = 1500;

// The first sample of `path` outside the workspace, as "leaves the workspace at t = ...".
std::optional<std::string> path_violation(const RobotConfig& robot, double margin_m,
                                          const Trajectory& path) {
  const double d = path.duration_s();
  const int n = std::clamp(static_cast<int>(std::ceil(d / kPathSampleStepS)), kMinPathSamples,
                           kMaxPathSamples);
  for (int k = 0; k <= n; ++k) {
    const double t = d * static_cast<double>(k) / static_cast<double>(n);
    const Eigen::Vector3d p = path.at(t).position;
    if (const std::string why = workspace_violation(robot, p, margin_m); !why.empty())
      return "leaves the workspace at t = " + fixed_text(t, 2) + " s: " + point_text(p) + " " + why;
  }
  return std::nullopt;
}

// What movement `index` of the schedule is, for a message: "the path to targets[1]".
// A movement planned live names where it starts from (`from`).
std::string movement_text(const MovementSchedule& schedule, std::size_t index, std::size_t option,
                          const std::string& from = "") {
  const Movement& m = schedule.movements[index];
  const bool over = m.kind == ExerciseKind::up_and_over && !m.starts_where_previous_ended;
  if (m.is_return) {
    const bool first =
        index == 0 || schedule.movements[index - 1].exercise_index != m.exercise_index;
    if (first && index > 0) {
      return std::string("the move ") + (over ? "over the obstacle " : "") + "to its start from " +
             (from.empty()
                  ? "where exercises[" +
                        std::to_string(schedule.movements[index - 1].exercise_index) + "] ends"
                  : from);
    }
    return (over ? "the return over the obstacle to \"from\"" : "the return to start") +
           (from.empty() ? "" : " from " + from);
  }
  switch (m.kind) {
    case ExerciseKind::point_to_point: {
      std::size_t k = 0;
      for (std::size_t i = index; i-- > 0;) {
        const Movement& before = schedule.movements[i];
        if (before.exercise_index != m.exercise_index || before.repetition != m.repetition) break;
        if (!before.is_return) ++k;
      }
      return "the path to targets[" + std::to_string(k) + "]";
    }
    case ExerciseKind::up_and_over:
      return "the path over the obstacle to \"to\"";
    case ExerciseKind::superposition:
      return "the path to target with its parts";
    case ExerciseKind::fork:
      return "the path to targets[" + std::to_string(option) + "]";
    case ExerciseKind::intercept:
      return "the reach to the interception point";
  }
  return "a movement";
}

}  // namespace

// Every planned path stays in the workspace: each movement's path, each path a fork offers, and
// a movement planned live from where the previous one ended (a fork's return) from each of the
// previous movement's possible ends.
Status check_plan_paths(const Plan& plan, const MovementSchedule& schedule,
                        const RobotConfig& robot, double margin_m, const std::string& list_field) {
  auto refuse = [&](const Movement& m, const std::string& text, const std::string& why) {
    const std::string f = list_field + "[" + std::to_string(m.exercise_index) + "]";
    return invalid(f, f + ": " + text + " " + why);
  };
  for (std::size_t index = 0; index < schedule.movements.size(); ++index) {
    const Movement& m = schedule.movements[index];
    for (std::size_t i = 0; i < m.option_count(); ++i) {
      if (auto why = path_violation(robot, margin_m, m.option_path(i)))
        return refuse(m, movement_text(schedule, index, i), *why);
    }
    if (!m.starts_where_previous_ended || index == 0) continue;
    const Movement& previous = schedule.movements[index - 1];
    const Exercise& e = plan.exercises[static_cast<std::size_t>(m.exercise_index)];
    for (std::size_t i = 0; i < previous.option_count(); ++i) {
      if ((previous.option(i) - m.path.start()).norm() < 1e-12) continue;  // checked above
      // As MovementSchedule plans it: a reach of the exercise's duration and time map.
      TrajectorySpec spec;
      spec.from.p = previous.option(i);
      spec.to.p = m.path.end();
      spec.duration_s = e.duration_s;
      spec.time_map = e.time_map;
      auto path = Trajectory::build(spec);
      const Trajectory line =
          path ? std::move(*path) : Trajectory::min_jerk(spec.from.p, spec.to.p, spec.duration_s);
      if (auto why = path_violation(robot, margin_m, line)) {
        std::string from = "targets[" + std::to_string(i) + "]";
        if (previous.kind != ExerciseKind::fork) from = "the interception point";
        if (previous.exercise_index != m.exercise_index)
          from = "exercises[" + std::to_string(previous.exercise_index) + "]." + from;
        return refuse(m, movement_text(schedule, index, 0, from), *why);
      }
    }
  }
  return Ok{};
}

}  // namespace bead::engine
