#pragma once

// Closed forms of the papers, written out independently of the library (monomial forms straight
// from the equations, not the library's factored ones), for the trajectory tests to compare with.
// Amirabdollahian et al., "Minimum Jerk Trajectory Control for Rehabilitation and Haptic
// Applications" (eqs 2-27); Fligge et al., "Minimum Jerk for human catching movements in 3D"
// (eqs 3, 5, 6).

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "engine/trajectory/trajectory_point.hpp"

namespace bead::engine::closed_form {

// A scalar and its first three derivatives.
struct Scalar {
  double v0 = 0.0;
  double v1 = 0.0;
  double v2 = 0.0;
  double v3 = 0.0;
};

// Fligge eq 3 in epsilon = t / t_f, written as the paper does, position only:
// x(t) = x0 + (x0 - xf)(15 e^4 - 6 e^5 - 10 e^3).
inline Eigen::Vector3d fligge_eq3_position(const Eigen::Vector3d& x0, const Eigen::Vector3d& xf,
                                           double tf, double t) {
  const double e = std::clamp(t / tf, 0.0, 1.0);
  const double e3 = e * e * e;
  return x0 + (x0 - xf) * (15.0 * e3 * e - 6.0 * e3 * e * e - 10.0 * e3);
}

// The normalised minimum-jerk profile s(e) = 10 e^3 - 15 e^4 + 6 e^5 and its e derivatives.
inline Scalar min_jerk_e(double e) {
  return {10.0 * std::pow(e, 3) - 15.0 * std::pow(e, 4) + 6.0 * std::pow(e, 5),
          30.0 * e * e - 60.0 * std::pow(e, 3) + 30.0 * std::pow(e, 4),
          60.0 * e - 180.0 * e * e + 120.0 * std::pow(e, 3), 60.0 - 360.0 * e + 360.0 * e * e};
}

// The same in tau = 2 e - 1 (d e / d tau = 1/2).
inline Scalar min_jerk_tau(double tau) {
  const Scalar s = min_jerk_e(0.5 * (tau + 1.0));
  return {s.v0, s.v1 / 2.0, s.v2 / 4.0, s.v3 / 8.0};
}

// Amirabdollahian eqs 3-9 per unit displacement (Delta_p = 1, p_start = 0, so a = 1/2):
// p = 1/2 + b tau + d tau^3 + f tau^5 + h tau^7.
inline Scalar tau7(double r, double tau) {
  const double b = r;
  const double d = 35.0 / 16.0 - 3.0 * b;  // eq 6
  const double f = 3.0 * b - 21.0 / 8.0;   // eq 7
  const double h = 15.0 / 16.0 - b;        // eq 8
  const double t2 = tau * tau;
  const double t3 = t2 * tau;
  const double t4 = t2 * t2;
  const double t5 = t4 * tau;
  const double t6 = t4 * t2;
  const double t7 = t6 * tau;
  return {0.5 + b * tau + d * t3 + f * t5 + h * t7, b + 3.0 * d * t2 + 5.0 * f * t4 + 7.0 * h * t6,
          6.0 * d * tau + 20.0 * f * t3 + 42.0 * h * t5, 6.0 * d + 60.0 * f * t2 + 210.0 * h * t4};
}

// Amirabdollahian eq 12 with eqs 13-15 per unit height (a = 1, c = -3, e = 3, g = -1):
// q = 1 - 3 tau^2 + 3 tau^4 - tau^6.
inline Scalar lift(double tau) {
  const double t2 = tau * tau;
  const double t3 = t2 * tau;
  const double t4 = t2 * t2;
  const double t5 = t4 * tau;
  const double t6 = t4 * t2;
  return {1.0 - 3.0 * t2 + 3.0 * t4 - t6, -6.0 * tau + 12.0 * t3 - 6.0 * t5,
          -6.0 + 36.0 * t2 - 30.0 * t4, 72.0 * tau - 120.0 * t3};
}

// tau(t) and its time derivatives, resting at -1 before 0 and at +1 after d.
struct Map {
  double tau = -1.0;
  double w1 = 0.0;
  double w2 = 0.0;
  double w3 = 0.0;
};

// Amirabdollahian eq 23 with t_start = 0, t_end = d: tau = 1 + (2 / d)(t - d).
inline Map linear_map(double d, double t) {
  if (t < 0.0) return {-1.0, 0.0, 0.0, 0.0};
  if (t > d) return {1.0, 0.0, 0.0, 0.0};
  return {1.0 + (2.0 / d) * (t - d), 2.0 / d, 0.0, 0.0};
}

// Amirabdollahian eqs 24-27: tau = a t^2 + b t + c, c = -1, a = 2 / d^2 - b / d.
inline Map quadratic_map(double d, double b, double t) {
  if (t < 0.0) return {-1.0, 0.0, 0.0, 0.0};
  if (t > d) return {1.0, 0.0, 0.0, 0.0};
  const double a = 2.0 / (d * d) - b / d;
  return {a * t * t + b * t - 1.0, 2.0 * a * t + b, 2.0 * a, 0.0};
}

// d^n/dt^n of S(tau(t)), the chain rule written out.
inline Scalar compose(const Scalar& s, const Map& m) {
  return {s.v0, s.v1 * m.w1, s.v2 * m.w1 * m.w1 + s.v1 * m.w2,
          s.v3 * m.w1 * m.w1 * m.w1 + 3.0 * s.v2 * m.w1 * m.w2 + s.v1 * m.w3};
}

inline TrajectoryPoint along(const Eigen::Vector3d& base, const Eigen::Vector3d& direction,
                             const Scalar& g) {
  TrajectoryPoint p;
  p.position = base + g.v0 * direction;
  p.velocity = g.v1 * direction;
  p.acceleration = g.v2 * direction;
  p.jerk = g.v3 * direction;
  return p;
}

// Rest-to-rest minimum jerk from `from` to `to` in time T under the linear map, at time t.
inline TrajectoryPoint min_jerk(const Eigen::Vector3d& from, const Eigen::Vector3d& to, double T,
                                double t) {
  const Eigen::Vector3d D = to - from;
  // Rests outside [0, T]; on the closed interval the boundary samples carry the boundary jerk.
  if (t < 0.0) return along(from, D, {});
  if (t > T) return along(to, D, {});
  const Scalar s = min_jerk_e(t / T);
  return along(from, D, {s.v0, s.v1 / T, s.v2 / (T * T), s.v3 / (T * T * T)});
}

// The same under any map.
inline TrajectoryPoint min_jerk_mapped(const Eigen::Vector3d& from, const Eigen::Vector3d& to,
                                       const Map& m) {
  return along(from, to - from, compose(min_jerk_tau(m.tau), m));
}

// Amirabdollahian eq 3 in 3D: p = (p_start + p_end) / 2 + Delta_p (b tau + d tau^3 + ...).
inline TrajectoryPoint tau7_mapped(const Eigen::Vector3d& from, const Eigen::Vector3d& to, double r,
                                   const Map& m) {
  Scalar g = compose(tau7(r, m.tau), m);
  g.v0 -= 0.5;
  return along(0.5 * (from + to), to - from, g);
}

// Eq 18: the tau7 movement plus the lift of eq 12 on z, on the same tau.
inline TrajectoryPoint up_and_over_mapped(const Eigen::Vector3d& from, const Eigen::Vector3d& to,
                                          double r, double H, const Map& m) {
  TrajectoryPoint p = tau7_mapped(from, to, r, m);
  const Scalar q = compose(lift(m.tau), m);
  p.position.z() += H * q.v0;
  p.velocity.z() += H * q.v1;
  p.acceleration.z() += H * q.v2;
  p.jerk.z() += H * q.v3;
  return p;
}

// The integral of p'''^2 over tau in [-1, 1] for the tau7 polynomial per unit displacement
// (Amirabdollahian eq 10), expanded by hand: p''' = 6d + 60 f tau^2 + 210 h tau^4.
inline double tau7_jerk_param(double r) {
  const double d = 35.0 / 16.0 - 3.0 * r;
  const double f = 3.0 * r - 21.0 / 8.0;
  const double h = 15.0 / 16.0 - r;
  return 2.0 * (36.0 * d * d + 240.0 * d * f + 504.0 * d * h + 720.0 * f * f + 3600.0 * f * h +
                4900.0 * h * h);
}

// Composite Simpson over each piece between `cuts`, the end samples of each piece nudged inside
// it so that a quantity that jumps at a cut is taken from the piece's own side.
inline double simpson(const std::function<double(double)>& f, std::vector<double> cuts,
                      int intervals_per_piece) {
  std::sort(cuts.begin(), cuts.end());
  double total = 0.0;
  for (std::size_t i = 0; i + 1 < cuts.size(); ++i) {
    const double a = cuts[i];
    const double b = cuts[i + 1];
    if (!(b > a)) continue;
    const int n = intervals_per_piece + intervals_per_piece % 2;
    const double h = (b - a) / n;
    const double nudge = 1e-12 * (b - a);
    double sum = f(a + nudge) + f(b - nudge);
    for (int k = 1; k < n; ++k) sum += (k % 2 == 1 ? 4.0 : 2.0) * f(a + k * h);
    total += sum * h / 3.0;
  }
  return total;
}

// |actual - expected| (infinity norm) within tol * max(1, |expected|).
inline ::testing::AssertionResult near(const Eigen::Vector3d& actual,
                                       const Eigen::Vector3d& expected, double tol) {
  const double err = (actual - expected).lpNorm<Eigen::Infinity>();
  const double bound = tol * std::max(1.0, expected.lpNorm<Eigen::Infinity>());
  if (err <= bound) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure()
         << "actual (" << actual.transpose() << ") expected (" << expected.transpose() << ") error "
         << err << " > " << bound;
}

inline ::testing::AssertionResult near(double actual, double expected, double tol) {
  const double err = std::abs(actual - expected);
  const double bound = tol * std::max(1.0, std::abs(expected));
  if (err <= bound) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure()
         << "actual " << actual << " expected " << expected << " error " << err << " > " << bound;
}

// Every field of two points within tol (relative to each expected magnitude, at least 1).
inline ::testing::AssertionResult same_point(const TrajectoryPoint& actual,
                                             const TrajectoryPoint& expected, double tol) {
  const char* names[] = {"position", "velocity", "acceleration", "jerk"};
  const Eigen::Vector3d* a[] = {&actual.position, &actual.velocity, &actual.acceleration,
                                &actual.jerk};
  const Eigen::Vector3d* e[] = {&expected.position, &expected.velocity, &expected.acceleration,
                                &expected.jerk};
  for (int i = 0; i < 4; ++i) {
    if (auto r = near(*a[i], *e[i], tol); !r)
      return ::testing::AssertionFailure() << names[i] << ": " << r.message();
  }
  return ::testing::AssertionSuccess();
}

// Velocity, acceleration and jerk against central differences of the field below them.
inline ::testing::AssertionResult consistent_by_differences(
    const std::function<TrajectoryPoint(double)>& at, double t, double h = 1e-5,
    double tol = 1e-6) {
  const TrajectoryPoint p = at(t);
  const TrajectoryPoint lo = at(t - h);
  const TrajectoryPoint hi = at(t + h);
  if (auto r = near(p.velocity, (hi.position - lo.position) / (2.0 * h), tol); !r)
    return ::testing::AssertionFailure() << "velocity at t = " << t << ": " << r.message();
  if (auto r = near(p.acceleration, (hi.velocity - lo.velocity) / (2.0 * h), tol); !r)
    return ::testing::AssertionFailure() << "acceleration at t = " << t << ": " << r.message();
  if (auto r = near(p.jerk, (hi.acceleration - lo.acceleration) / (2.0 * h), tol); !r)
    return ::testing::AssertionFailure() << "jerk at t = " << t << ": " << r.message();
  return ::testing::AssertionSuccess();
}

inline bool all_finite(const TrajectoryPoint& p) {
  return p.position.allFinite() && p.velocity.allFinite() && p.acceleration.allFinite() &&
         p.jerk.allFinite();
}

}  // namespace bead::engine::closed_form
