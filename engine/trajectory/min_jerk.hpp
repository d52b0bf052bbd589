#pragma once

#include <Eigen/Core>

#include "engine/trajectory/trajectory_point.hpp"

namespace bead::engine {

// Rest-to-rest minimum-jerk movement in 3D, Flash–Hogan (Fligge eq 3):
//   x(t) = x0 + (xf - x0) (10 e^3 - 15 e^4 + 6 e^5),  e = t / tf.
// Before t = 0 it rests at `from`, after t = duration_s at `to`.
struct MinJerk {
  Eigen::Vector3d from = Eigen::Vector3d::Zero();
  Eigen::Vector3d to = Eigen::Vector3d::Zero();
  double duration_s = 1.0;

  TrajectoryPoint at(double t_s) const;
  // Closed-form integral of |jerk|^2 over [0, duration_s]: 720 |xf - x0|^2 / tf^5.
  double jerk_cost() const;
};

}  // namespace bead::engine
