#pragma once

#include <string>

#include "engine/core/result.hpp"
#include "engine/device/robot_config.hpp"
#include "engine/therapy/movement_schedule.hpp"
#include "engine/therapy/plan.hpp"

namespace bead::engine {

// Every planned path of a plan stays at least margin_m inside the workspace: each movement's
// path, each path a fork offers, and a movement planned live from where the previous one ended
// (a fork's return, the move after a catch) from each of its possible ends. The first sample
// outside is an Error on the exercise (`list_field`[i]) saying which path and when.
Status check_plan_paths(const Plan& plan, const MovementSchedule& schedule,
                        const RobotConfig& robot, double margin_m, const std::string& list_field);

}  // namespace bead::engine
