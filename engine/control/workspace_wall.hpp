#pragma once

#include <Eigen/Core>

#include "engine/device/robot_config.hpp"

namespace bead::engine {

// The soft wall inside the device's hard stops (the ODE joint stops at the workspace limits):
// within margin_m of a limit a spring-damper pushes the end effector back inward.
struct WorkspaceWallConfig {
  double margin_m = 0.01;
  double stiffness_n_per_m = 2000.0;  // 20 N at the hard stop
  double damping_ns_per_m = 50.0;     // on outward motion only
};

struct WallForce {
  Eigen::Vector3d force_n = Eigen::Vector3d::Zero();
  double penetration_m = 0.0;  // deepest way into the band of any limit; 0: the wall is idle
};

// Sum over the five faces of the cylinder segment (inner and outer radius, both rotation
// limits, top and bottom). The force only ever points inward.
WallForce workspace_wall_force(const RobotConfig& robot, const WorkspaceWallConfig& wall,
                               const Eigen::Vector3d& position, const Eigen::Vector3d& velocity);

}  // namespace bead::engine
