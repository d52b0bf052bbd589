#pragma once

#include <Eigen/Core>
#include <string>

#include "engine/device/robot_config.hpp"

namespace bead::engine {

// The robot's reachable workspace: a cylinder segment around the column axis, which stands at
// x = radial_centre_m() in front of the workspace centre (docs/api.md).
struct CylinderCoordinates {
  double radius_m = 0.0;      // from the column axis
  double rotation_rad = 0.0;  // 0 points from the column toward the patient (-x)
  double height_m = 0.0;
};

CylinderCoordinates to_cylinder(const RobotConfig& robot, const Eigen::Vector3d& p);

// Empty when p is inside the workspace, shrunk by margin_m on every side; otherwise a sentence
// saying which limit it is past, for an error message.
std::string workspace_violation(const RobotConfig& robot, const Eigen::Vector3d& p,
                                double margin_m = 0.0);

}  // namespace bead::engine
