#include "engine/control/bead_spring.hpp"

#include <algorithm>

namespace bead::engine {

Eigen::Vector3d bead_spring_force(const BeadSpringConfig& config, const TrajectoryPoint& bead,
                                  const DeviceState& hand) {
  const double a = std::clamp(config.assistance, 0.0, 1.0);
  return a * (config.stiffness_n_per_m * (bead.position - hand.position) +
              config.damping_ns_per_m * (bead.velocity - hand.velocity));
}

}  // namespace bead::engine
