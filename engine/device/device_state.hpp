#pragma once

#include <Eigen/Core>

namespace bead::engine {

// What a haptic device reports each tick, in the robot base frame (SI units).
struct DeviceState {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // end effector
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  // Force the patient exerts on the end effector, from the force sensor at the coupling.
  Eigen::Vector3d interaction_force = Eigen::Vector3d::Zero();
  bool enabled = false;
  bool coupled = true;  // false after the orthosis broke away
};

}  // namespace bead::engine
