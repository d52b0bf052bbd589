#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <string>

#include "engine/core/result.hpp"
#include "engine/device/robot_config.hpp"
#include "engine/therapy/movement_schedule.hpp"
#include "engine/therapy/plan.hpp"

namespace bead::engine {

// The rules a plan must meet on a robot beyond each field's own range (docs/api.md "Plans",
// "Validation"), as Trajectory::build checks a trajectory spec: points and planned paths inside
// the workspace, an up-and-over's apex, a fork's geometry, initiating forces below the force
// caps, a ball the robot can reach, the time map a mode allows. Every rejection names the field
// by its path under `path` ("plan.exercises[2].targets[1]") and says why.

// A session has at most this many movements.
inline constexpr std::size_t kMaxPlanMovements = 2000;

// A fork needs the patient to choose, so it cannot be passive. `mode_defaulted`: the mode was
// not given (the message says so).
Status check_kind_and_mode(ExerciseKind kind, TherapyMode mode, const std::string& mode_field,
                           bool mode_defaulted = false);

// `p` lies inside the workspace, clear of the soft wall's band: else an Error on `field`.
Status check_plan_point(const RobotConfig& robot, const Eigen::Vector3d& p,
                        const std::string& field);

// One exercise of a plan whose own force cap is `plan_cap_n`; `path` names the exercise.
Status check_exercise(const Exercise& e, double plan_cap_n, const RobotConfig& robot,
                      const std::string& path);

// The plan expanded into its movements (no further than one too many): at most
// kMaxPlanMovements, every planned path inside the workspace. `exercises_field` names the list.
Result<MovementSchedule> check_plan_movements(const Plan& plan, const RobotConfig& robot,
                                              const std::string& exercises_field);

// Every rule for every exercise, then the movements; the plan's schedule when it passes.
// `path` names the plan ("plan").
Result<MovementSchedule> check_plan(const Plan& plan, const RobotConfig& robot,
                                    const std::string& path);

}  // namespace bead::engine
