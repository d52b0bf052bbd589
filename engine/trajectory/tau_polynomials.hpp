#pragma once

#include "engine/trajectory/time_map.hpp"

namespace bead::engine {

// A scalar function and its first three derivatives, all at one point.
struct Derivatives {
  double value = 0.0;
  double d1 = 0.0;
  double d2 = 0.0;
  double d3 = 0.0;
};

// The rest-to-rest shapes of the papers as scalar polynomials in tau in [-1, 1], derivatives
// with respect to tau. Point-to-point shapes run from 0 at tau = -1 to 1 at tau = +1, so that
// position = (1 - s) from + s to; they are written in factored form so that the boundary
// velocity and acceleration are exactly zero.

// Flash-Hogan minimum jerk (Fligge eq 3) with e = (tau + 1) / 2: s = 10 e^3 - 15 e^4 + 6 e^5.
Derivatives min_jerk_shape(double tau);

// Amirabdollahian eq 3, p = a + b tau + d tau^3 + f tau^5 + h tau^7, per unit displacement
// (eq 9 Delta = 1) and shifted by 1/2 so that it runs from 0 to 1.
class OddTau7 {
 public:
  static constexpr double kMinimumJerkRatio = 15.0 / 16.0;  // eq 11
  // p' >= 0 on [-1, 1] (no reversal) exactly for 0 <= r <= 35/32: p' = (1 - tau^2)^2 (r + k tau^2)
  // with k = 105/16 - 7 r.
  static constexpr double kMaxMonotonicRatio = 35.0 / 32.0;

  explicit OddTau7(double mid_velocity_ratio = kMinimumJerkRatio);

  Derivatives at(double tau) const;
  double mid_velocity_ratio() const { return b_; }

 private:
  double b_;  // eq 5, the mid velocity dp/dtau at tau = 0 per unit displacement
  double d_;  // eq 6
  double f_;  // eq 7
  double h_;  // eq 8
  double k_;  // 105/16 - 7 b, of the factored derivative
};

// Amirabdollahian eq 12 with eqs 13-15 (g = -H, c = -3H, e = 3H, a = H above the start) per
// unit height: lift = 1 - 3 tau^2 + 3 tau^4 - tau^6 = (1 - tau^2)^3. 1 at tau = 0, 0 with zero
// velocity and acceleration at tau = +-1.
Derivatives lift_shape(double tau);

// Time derivatives of f(tau(t)) by the chain rule (Faa di Bruno) from its tau derivatives.
inline Derivatives through_time_map(const Derivatives& f, const TauState& s) {
  const double r2 = s.rate * s.rate;
  return {f.value, f.d1 * s.rate, f.d2 * r2 + f.d1 * s.rate2,
          f.d3 * r2 * s.rate + 3.0 * f.d2 * s.rate * s.rate2 + f.d1 * s.rate3};
}

}  // namespace bead::engine
