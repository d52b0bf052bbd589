#pragma once

#include <Eigen/Core>

#include "engine/device/device_state.hpp"
#include "engine/trajectory/trajectory_point.hpp"

namespace bead::engine {

// Virtual spring-damper between the bead (the trajectory's current point) and the end effector
// (Amirabdollahian, Fig. 3). `assistance` (0..1) scales both.
struct BeadSpringConfig {
  double stiffness_n_per_m = 1000.0;
  double damping_ns_per_m = 40.0;
  double assistance = 1.0;
};

Eigen::Vector3d bead_spring_force(const BeadSpringConfig& config, const TrajectoryPoint& bead,
                                  const DeviceState& hand);

}  // namespace bead::engine
