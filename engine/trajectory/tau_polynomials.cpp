#include "engine/trajectory/tau_polynomials.hpp"

namespace bead::engine {

Derivatives min_jerk_shape(double tau) {
  // Fligge eq 3 in e = (tau + 1) / 2, d e / d tau = 1/2; the derivatives in factored form:
  // s' = 30 e^2 (1 - e)^2, s'' = 60 e (1 - e)(1 - 2e), s''' = 60 (1 - 6e + 6e^2).
  const double e = 0.5 * (tau + 1.0);
  const double u = 1.0 - e;
  return {e * e * e * (10.0 + e * (-15.0 + 6.0 * e)), 15.0 * e * e * u * u,
          15.0 * e * u * (1.0 - 2.0 * e), 7.5 * (1.0 - 6.0 * e * u)};
}

OddTau7::OddTau7(double mid_velocity_ratio)
    : b_(mid_velocity_ratio),
      d_(35.0 / 16.0 - 3.0 * mid_velocity_ratio),
      f_(3.0 * mid_velocity_ratio - 21.0 / 8.0),
      h_(15.0 / 16.0 - mid_velocity_ratio),
      k_(105.0 / 16.0 - 7.0 * mid_velocity_ratio) {}

Derivatives OddTau7::at(double tau) const {
  // With w = 1 - tau^2 and q = b + k tau^2: p' = w^2 q, p'' = 2 tau w (k w - 2 q),
  // p''' = 2 w (k w - 2 q) - 4 tau^2 (k w - 2 q) - 12 k tau^2 w.
  const double t2 = tau * tau;
  const double w = 1.0 - t2;
  const double q = b_ + k_ * t2;
  const double g = k_ * w - 2.0 * q;
  const double p = tau * (b_ + t2 * (d_ + t2 * (f_ + t2 * h_)));
  return {0.5 + p, w * w * q, 2.0 * tau * w * g, 2.0 * w * g - 4.0 * t2 * g - 12.0 * k_ * t2 * w};
}

Derivatives lift_shape(double tau) {
  // (1 - tau^2)^3: ' = -6 tau w^2, '' = 6 w (5 tau^2 - 1), ''' = 24 tau (3 - 5 tau^2).
  const double t2 = tau * tau;
  const double w = 1.0 - t2;
  return {w * w * w, -6.0 * tau * w * w, 6.0 * w * (5.0 * t2 - 1.0), 24.0 * tau * (3.0 - 5.0 * t2)};
}

}  // namespace bead::engine
