// A plan drawn from its planned paths (the preview's geometry) as a small SVG: a top view (x,
// toward the robot, up the page; y, the patient's right, to the right) beside a side view (x to
// the right, z up), each with the patient's reach where one is given. The exercise library's
// pictures (docs/api.md "Exercise library").
#pragma once

#include <string>

#include "engine/analysis/reach_workspace.hpp"
#include "engine/therapy/movement_schedule.hpp"

namespace bead::server {

// `title` is the picture's accessible name.
std::string plan_picture_svg(const engine::MovementSchedule& schedule,
                             const engine::ReachWorkspace* reach, const std::string& title);

}  // namespace bead::server
