#pragma once

#include <Eigen/Core>
#include <array>

#include "engine/trajectory/trajectory_point.hpp"

namespace bead::engine {

// Position, velocity and acceleration at one end of a movement.
struct BoundaryState {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  Eigen::Vector3d a = Eigen::Vector3d::Zero();

  bool at_rest() const { return v.isZero(0.0) && a.isZero(0.0); }
};

// The general minimum-jerk solution between arbitrary boundary states (Fligge eq 5,
// x(t) = a0 + a1 t + ... + a5 t^5 per axis, coefficients from eq 6), on t in [0, duration_s].
// Used for replanning from a moving hand and for fitting recorded movements.
class Quintic {
 public:
  Quintic() = default;
  Quintic(const BoundaryState& from, const BoundaryState& to, double duration_s);

  // Evaluated on [0, duration_s]; outside it the polynomial is extrapolated (callers clamp).
  TrajectoryPoint at(double t_s) const;
  double duration_s() const { return duration_s_; }
  const std::array<Eigen::Vector3d, 6>& coefficients() const { return a_; }

 private:
  // Eigen leaves a default-constructed vector unset; a default quintic is all zeros.
  std::array<Eigen::Vector3d, 6> a_{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(),
                                    Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(),
                                    Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  double duration_s_ = 0.0;
};

}  // namespace bead::engine
