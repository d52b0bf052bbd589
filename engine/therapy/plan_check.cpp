#include "engine/therapy/plan_check.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <utility>
#include <vector>

#include "engine/control/workspace_wall.hpp"
#include "engine/core/number_text.hpp"
#include "engine/device/workspace.hpp"
#include "engine/therapy/field_for_people.hpp"
#include "engine/therapy/intercept_plan.hpp"
#include "engine/therapy/plan_paths.hpp"

namespace bead::engine {
namespace {

// Plan points keep clear of the soft wall's band inside the device's limits.
const double kWallMarginM = WorkspaceWallConfig{}.margin_m;
// Fork targets closer together than this, as seen from the start, make the choice ambiguous.
constexpr double kMinForkAngleDeg = 20.0;
constexpr double kMaxLaunchDistanceM = 5.0;
constexpr double kMaxLaunchSpeedMPerS = 10.0;

std::string field_of(const std::string& path, const std::string& name) {
  return path.empty() ? name : path + "." + name;
}

std::string indexed(const std::string& name, std::size_t i) {
  return name + "[" + std::to_string(i) + "]";
}

// Why a time map the mode does not allow (mode_allows_time_map) is refused.
Status check_time_map_for_mode(const Exercise& e, const std::string& path) {
  if (mode_allows_time_map(e.mode, e.time_map.kind))
    return check_time_map(e.time_map, e.duration_s, field_of(path, "time_map"));
  const std::string f = field_of(path, "time_map.kind");
  if (e.mode == TherapyMode::active) {
    return invalid(f, f + ": mode \"active\" needs \"progress\" (got \"" +
                          to_string(e.time_map.kind) +
                          "\"): the active bead follows the patient's progress");
  }
  if (e.time_map.kind == TimeMapKind::progress) {
    return invalid(f, f +
                          ": progress needs mode \"active\" (the bead follows the patient's "
                          "progress); " +
                          (e.mode == TherapyMode::passive ? "a passive" : "an active_assisted") +
                          " bead runs on the clock");
  }
  return invalid(f, f + ": quadratic is not available in mode \"active_assisted\": the assisted "
                        "movement is replanned from the hand's state as a general quintic (Fligge "
                        "eq 6) on the linear clock; use \"linear\"");
}

Status check_threshold_below_caps(const Exercise& e, double plan_cap_n, const RobotConfig& robot,
                                  const std::string& path) {
  if (!waits_for_initiation(e.kind, e.mode)) return Ok{};
  const double cap = std::min({e.force_cap_n, plan_cap_n, robot.force_cap_n});
  if (e.force_threshold_n < cap) return Ok{};
  const std::string f = field_of(path, "force_threshold_n");
  const char* which = cap == e.force_cap_n ? "force_cap_n"
                      : cap == plan_cap_n  ? "the plan's force_cap_n"
                                           : "the device's cap";
  return invalid(f, f + ": " + number_text(e.force_threshold_n) +
                        " N is at or above the force cap of " + number_text(cap) + " N (" + which +
                        "); the patient's initiating force must be below the force cap");
}

// The points of an exercise that must lie in the workspace, by the field that gives them.
std::vector<std::pair<std::string, Eigen::Vector3d>> named_points(const Exercise& e) {
  switch (e.kind) {
    case ExerciseKind::up_and_over:
      return {{"from", e.start}, {"to", e.targets.empty() ? e.start : e.targets.front()}};
    case ExerciseKind::superposition:
      return {{"start", e.start}, {"target", e.targets.empty() ? e.start : e.targets.front()}};
    default: {
      std::vector<std::pair<std::string, Eigen::Vector3d>> points{{"start", e.start}};
      for (std::size_t i = 0; i < e.targets.size(); ++i)
        points.emplace_back(indexed("targets", i), e.targets[i]);
      return points;
    }
  }
}

Status check_apex(const Exercise& e, const RobotConfig& robot, const std::string& path) {
  if (e.kind != ExerciseKind::up_and_over || e.targets.empty()) return Ok{};
  const Eigen::Vector3d apex =
      0.5 * (e.start + e.targets.front()) + e.height_m * Eigen::Vector3d::UnitZ();
  const std::string why = workspace_violation(robot, apex, kWallMarginM);
  if (why.empty()) return Ok{};
  const std::string f = field_of(path, "height_m");
  return invalid(f, f + ": the path's apex " + point_text(apex) +
                        " (height_m above the midpoint of from and to) " + why);
}

// A fork's choice is read from the direction of the patient's force (eqs 19-22): each target
// must lie away from the start and in a direction clearly apart from every other.
Status check_fork_geometry(const Exercise& e, const std::string& path) {
  if (e.kind != ExerciseKind::fork) return Ok{};
  for (std::size_t j = 0; j < e.targets.size(); ++j) {
    const std::string f = field_of(path, indexed("targets", j));
    const Eigen::Vector3d vj = e.targets[j] - e.start;
    if (vj.norm() <= e.target_radius_m) {
      return invalid(f, f + " is " + fixed_text(vj.norm(), 3) +
                            " m from start, within target_radius_m (" +
                            number_text(e.target_radius_m) +
                            " m): a fork's targets must lie away from start, in the direction "
                            "the patient's force chooses them by");
    }
    for (std::size_t i = 0; i < j; ++i) {
      const Eigen::Vector3d vi = e.targets[i] - e.start;
      const double c = std::clamp(vi.dot(vj) / (vi.norm() * vj.norm()), -1.0, 1.0);
      const double degrees = std::acos(c) * 180.0 / std::numbers::pi;
      if (degrees < kMinForkAngleDeg) {
        return invalid(
            f, f + " is " + fixed_text(degrees, 1) + "\u00b0 from " + indexed("targets", i) +
                   " as seen from start; a fork needs at least " + number_text(kMinForkAngleDeg) +
                   "\u00b0 between targets or the choice is ambiguous");
      }
    }
  }
  return Ok{};
}

// A single target at the start gives no direction to push toward: it would never initiate.
Status check_direction_to_push(const Exercise& e, const std::string& path) {
  if (e.mode != TherapyMode::active_assisted || e.kind == ExerciseKind::fork ||
      e.kind == ExerciseKind::intercept || e.targets.empty())
    return Ok{};
  const double d = (e.targets.front() - e.start).norm();
  if (d > e.target_radius_m) return Ok{};
  const std::string name = e.kind == ExerciseKind::up_and_over     ? "to"
                           : e.kind == ExerciseKind::superposition ? "target"
                                                                   : "targets[0]";
  const std::string f = field_of(path, name);
  return invalid(f, f + " is " + fixed_text(d, 3) +
                        " m from the start, within target_radius_m: an active_assisted movement "
                        "needs a direction to push toward");
}

Status check_launch(const Exercise& e, const RobotConfig& robot, const std::string& path) {
  if (e.kind != ExerciseKind::intercept) return Ok{};
  const std::string field = field_of(path, "launch");
  if (e.launch.position.norm() > kMaxLaunchDistanceM) {
    const std::string f = field + ".position";
    return invalid(f, f + " is " + fixed_text(e.launch.position.norm(), 3) +
                          " m from the workspace centre; a ball is launched within " +
                          number_text(kMaxLaunchDistanceM) + " m of it");
  }
  if (e.launch.velocity.norm() > kMaxLaunchSpeedMPerS) {
    const std::string f = field + ".velocity";
    return invalid(f, f + " is " + fixed_text(e.launch.velocity.norm(), 3) +
                          " m/s; a ball is launched at " + number_text(kMaxLaunchSpeedMPerS) +
                          " m/s at most");
  }
  // The same search as MovementSchedule::from_plan.
  InterceptSearch search;
  search.window_s = e.duration_s;
  const auto meet = plan_intercept(robot, e.start, e.launch, search);
  if (!meet) {
    return invalid(field, field +
                              " does not reach the robot: the ball never enters the workspace "
                              "within duration_s (" +
                              number_text(e.duration_s) + " s) after its launch (looking from " +
                              number_text(search.min_lead_s) + " s after the launch on, at least " +
                              number_text(search.margin_m) + " m inside its limits)");
  }
  // The planned reach to the meeting point (minimum jerk, peak speed 1.875 D / T) must be
  // within the device's speed cap, or the robot could not take the hand there in time.
  const double distance = (meet->point - e.start).norm();
  const double peak = 1.875 * distance / meet->t_s;
  if (peak > robot.speed_cap_m_per_s) {
    return invalid(field, field + " is met " + fixed_text(distance, 3) + " m from start " +
                              fixed_text(meet->t_s, 2) +
                              " s after its launch: the reach there would peak at " +
                              fixed_text(peak, 2) + " m/s, above the device's speed cap of " +
                              number_text(robot.speed_cap_m_per_s) + " m/s");
  }
  return Ok{};
}

}  // namespace

Status check_kind_and_mode(ExerciseKind kind, TherapyMode mode, const std::string& mode_field,
                           bool mode_defaulted) {
  if (kind_takes_mode(kind, mode)) return Ok{};
  const std::string& f = mode_field;
  return invalid(f, f + ": a fork needs mode \"active_assisted\" or \"active\" (got \"" +
                        std::string(to_string(mode)) + "\"" +
                        (mode_defaulted ? ", the default" : "") +
                        "): the patient chooses the target, and the robot cannot move the arm "
                        "passively to a choice it does not know");
}

Status check_plan_point(const RobotConfig& robot, const Eigen::Vector3d& p,
                        const std::string& field) {
  const std::string why = workspace_violation(robot, p, kWallMarginM);
  if (why.empty()) return Ok{};
  return invalid(field, field_for_people(field) + " is outside the robot's reach: it " + why);
}

Status check_exercise(const Exercise& e, double plan_cap_n, const RobotConfig& robot,
                      const std::string& path) {
  if (auto st = check_kind_and_mode(e.kind, e.mode, field_of(path, "mode")); !st) return st;
  if (auto st = check_time_map_for_mode(e, path); !st) return st;
  if (auto st = check_threshold_below_caps(e, plan_cap_n, robot, path); !st) return st;
  for (const auto& [name, p] : named_points(e))
    if (auto st = check_plan_point(robot, p, field_of(path, name)); !st) return st;
  if (auto st = check_apex(e, robot, path); !st) return st;
  if (auto st = check_fork_geometry(e, path); !st) return st;
  if (auto st = check_direction_to_push(e, path); !st) return st;
  return check_launch(e, robot, path);
}

Result<MovementSchedule> check_plan_movements(const Plan& plan, const RobotConfig& robot,
                                              const std::string& exercises_field) {
  auto schedule = MovementSchedule::from_plan(plan, robot, kMaxPlanMovements);
  if (schedule.movements.size() > kMaxPlanMovements) {
    return invalid(exercises_field,
                   exercises_field + " add up to more than " + std::to_string(kMaxPlanMovements) +
                       " movements (repetitions × targets, with returns); a session may have at "
                       "most " +
                       std::to_string(kMaxPlanMovements));
  }
  if (auto st = check_plan_paths(plan, schedule, robot, kWallMarginM, exercises_field); !st)
    return st.error();
  if (plan.start_at_trial < 0 || plan.start_at_trial >= schedule.plan_trials) {
    // A sibling of the exercises: "plan.exercises" -> "plan.start_at_trial".
    const auto dot = exercises_field.rfind('.');
    const std::string field =
        (dot == std::string::npos ? std::string() : exercises_field.substr(0, dot + 1)) +
        "start_at_trial";
    return invalid(field, field + " is " + std::to_string(plan.start_at_trial) +
                              ", but the plan has " + std::to_string(schedule.plan_trials) +
                              " trials: start at one of 0 to " +
                              std::to_string(schedule.plan_trials - 1));
  }
  return schedule;
}

Result<MovementSchedule> check_plan(const Plan& plan, const RobotConfig& robot,
                                    const std::string& path) {
  const std::string list = field_of(path, "exercises");
  if (plan.exercises.empty()) return invalid(list, list + " must have at least one exercise");
  for (std::size_t i = 0; i < plan.exercises.size(); ++i) {
    if (auto st = check_exercise(plan.exercises[i], plan.force_cap_n, robot, indexed(list, i)); !st)
      return st.error();
  }
  return check_plan_movements(plan, robot, list);
}

}  // namespace bead::engine
