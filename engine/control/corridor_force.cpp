#include "engine/control/corridor_force.hpp"

#include <algorithm>
#include <cmath>

namespace bead::engine {
namespace {

// Negative and NaN settings count as zero, so that the force cannot point outward.
double nonnegative(double x) {
  return x > 0.0 ? x : 0.0;
}

}  // namespace

Eigen::Vector3d corridor_force(const CorridorConfig& config,
                               const Eigen::Vector3d& nearest_path_point,
                               const Eigen::Vector3d& hand_position,
                               const Eigen::Vector3d& hand_velocity) {
  const Eigen::Vector3d zero = Eigen::Vector3d::Zero();
  if (!nearest_path_point.allFinite() || !hand_position.allFinite() || !hand_velocity.allFinite()) {
    return zero;
  }
  const Eigen::Vector3d d = hand_position - nearest_path_point;
  const double r = d.norm();
  const double corridor = nonnegative(config.corridor_m);
  if (!(r > corridor) || !std::isfinite(r)) return zero;
  const double a = std::min(nonnegative(config.assistance), 1.0);
  const double k = nonnegative(config.stiffness_n_per_m);
  const double b = nonnegative(config.damping_ns_per_m);
  const Eigen::Vector3d n = d / r;
  const double outward_speed = std::max(0.0, hand_velocity.dot(n));
  return -a * (k * (r - corridor) + b * outward_speed) * n;
}

}  // namespace bead::engine
