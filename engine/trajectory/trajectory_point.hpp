#pragma once

#include <Eigen/Core>

namespace bead::engine {

// A trajectory evaluated at one instant: position and its first three time derivatives (SI).
struct TrajectoryPoint {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  Eigen::Vector3d acceleration = Eigen::Vector3d::Zero();
  Eigen::Vector3d jerk = Eigen::Vector3d::Zero();
};

}  // namespace bead::engine
