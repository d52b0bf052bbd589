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

// Flash-Hogan minimum jerk (Fligge eq 3) in normalised time e in [0, 1]:
// s = 10 e^3 - 15 e^4 + 6 e^5, its derivatives with respect to e times `rate`^n, where rate is
// de/dx (1 / d for time, 1/2 for tau).
Derivatives min_jerk_in_e(double e, double rate);
// The same on tau: e = (tau + 1) / 2.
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

// Defined here so that the tick inlines them.

inline Derivatives min_jerk_in_e(double e, double rate) {
  // Derivatives in factored form, exactly zero at the ends:
  // s' = 30 e^2 (1 - e)^2, s'' = 60 e (1 - e)(1 - 2e), s''' = 60 (1 - 6e + 6e^2).
  const double u = 1.0 - e;
  const double r2 = rate * rate;
  return {e * e * e * (10.0 + e * (-15.0 + 6.0 * e)), 30.0 * e * e * u * u * rate,
          60.0 * e * u * (1.0 - 2.0 * e) * r2, 60.0 * (1.0 - 6.0 * e * u) * r2 * rate};
}

inline Derivatives min_jerk_shape(double tau) {
  return min_jerk_in_e(0.5 * (tau + 1.0), 0.5);
}

inline OddTau7::OddTau7(double mid_velocity_ratio)
    : b_(mid_velocity_ratio),
      d_(35.0 / 16.0 - 3.0 * mid_velocity_ratio),
      f_(3.0 * mid_velocity_ratio - 21.0 / 8.0),
      h_(15.0 / 16.0 - mid_velocity_ratio),
      k_(105.0 / 16.0 - 7.0 * mid_velocity_ratio) {}

inline Derivatives OddTau7::at(double tau) const {
  // With w = 1 - tau^2 and q = b + k tau^2: p' = w^2 q, p'' = 2 tau w (k w - 2 q),
  // p''' = 2 w (k w - 2 q) - 4 tau^2 (k w - 2 q) - 12 k tau^2 w.
  const double t2 = tau * tau;
  const double w = 1.0 - t2;
  const double q = b_ + k_ * t2;
  const double g = k_ * w - 2.0 * q;
  const double p = tau * (b_ + t2 * (d_ + t2 * (f_ + t2 * h_)));
  return {0.5 + p, w * w * q, 2.0 * tau * w * g, 2.0 * w * g - 4.0 * t2 * g - 12.0 * k_ * t2 * w};
}

inline Derivatives lift_shape(double tau) {
  // (1 - tau^2)^3: ' = -6 tau w^2, '' = 6 w (5 tau^2 - 1), ''' = 24 tau (3 - 5 tau^2).
  const double t2 = tau * tau;
  const double w = 1.0 - t2;
  return {w * w * w, -6.0 * tau * w * w, 6.0 * w * (5.0 * t2 - 1.0), 24.0 * tau * (3.0 - 5.0 * t2)};
}

}  // namespace bead::engine
