#pragma once

#include <Eigen/Core>

namespace bead::engine {

// The active mode's guidance (Amirabdollahian section VII): the robot stays passive while the
// hand is within corridor_m of the path and pushes it back when it strays further.
// `assistance` (0..1) scales the force.
struct CorridorConfig {
  double corridor_m = 0.02;
  double stiffness_n_per_m = 1000.0;
  double damping_ns_per_m = 40.0;  // on outward motion only
  double assistance = 1.0;
};

// With d = hand - nearest point of the path and r = |d|: zero while r <= corridor_m; beyond it
// F = -assistance (K (r - corridor_m) + B max(0, v.n)) n, n = d / r. The spring acts on the depth
// beyond the corridor, so it starts from zero at the edge; the damper resists only outward
// motion. The force never points away from the path. Non-finite inputs give zero.
Eigen::Vector3d corridor_force(const CorridorConfig& config,
                               const Eigen::Vector3d& nearest_path_point,
                               const Eigen::Vector3d& hand_position,
                               const Eigen::Vector3d& hand_velocity);

}  // namespace bead::engine
