#include "engine/trajectory/tau_polynomials.hpp"

#include <gtest/gtest.h>

#include <functional>

#include "closed_forms.hpp"

namespace bead::engine {
namespace {

namespace cf = closed_form;

void expect_same(const Derivatives& actual, const cf::Scalar& expected, double tol,
                 const std::string& where) {
  EXPECT_TRUE(cf::near(actual.value, expected.v0, tol)) << where << " value";
  EXPECT_TRUE(cf::near(actual.d1, expected.v1, tol)) << where << " d1";
  EXPECT_TRUE(cf::near(actual.d2, expected.v2, tol)) << where << " d2";
  EXPECT_TRUE(cf::near(actual.d3, expected.v3, tol)) << where << " d3";
}

// d1, d2 and d3 against central differences of value, d1 and d2.
void expect_differences(const std::function<Derivatives(double)>& f, double tau,
                        const std::string& where) {
  const double h = 1e-5;
  const Derivatives p = f(tau);
  const Derivatives lo = f(tau - h);
  const Derivatives hi = f(tau + h);
  EXPECT_TRUE(cf::near(p.d1, (hi.value - lo.value) / (2.0 * h), 1e-7)) << where;
  EXPECT_TRUE(cf::near(p.d2, (hi.d1 - lo.d1) / (2.0 * h), 1e-7)) << where;
  EXPECT_TRUE(cf::near(p.d3, (hi.d2 - lo.d2) / (2.0 * h), 1e-7)) << where;
}

std::vector<double> taus(int n) {
  std::vector<double> out;
  for (int i = 0; i <= n; ++i) out.push_back(-1.0 + 2.0 * i / n);
  return out;
}

TEST(TauPolynomialsMinJerk, IsFliggeEquation3InTau) {
  for (double tau : taus(200)) {
    expect_same(min_jerk_shape(tau), cf::min_jerk_tau(tau), 1e-12, "tau " + std::to_string(tau));
  }
}

TEST(TauPolynomialsMinJerk, RunsFromZeroToOneAndRestsExactlyAtTheEnds) {
  const Derivatives start = min_jerk_shape(-1.0);
  const Derivatives end = min_jerk_shape(1.0);
  EXPECT_EQ(start.value, 0.0);
  EXPECT_EQ(start.d1, 0.0);
  EXPECT_EQ(start.d2, 0.0);
  EXPECT_EQ(end.value, 1.0);
  EXPECT_EQ(end.d1, 0.0);
  EXPECT_EQ(end.d2, 0.0);
  // s''' in e is 60 at both ends, so 60 / 8 in tau.
  EXPECT_DOUBLE_EQ(start.d3, 7.5);
  EXPECT_DOUBLE_EQ(end.d3, 7.5);
  // Halfway at the middle with speed 30/16 * 1/2 ... ds/dtau = 15/16.
  EXPECT_DOUBLE_EQ(min_jerk_shape(0.0).value, 0.5);
  EXPECT_DOUBLE_EQ(min_jerk_shape(0.0).d1, 15.0 / 16.0);
  EXPECT_DOUBLE_EQ(min_jerk_shape(0.0).d2, 0.0);
}

TEST(TauPolynomialsMinJerk, DerivativesMatchFiniteDifferences) {
  for (double tau : taus(40)) expect_differences(min_jerk_shape, tau, std::to_string(tau));
}

TEST(TauPolynomialsOddTau7, IsAmirabdollahianEquation3) {
  for (double r : {0.0, 0.3, 0.7, 15.0 / 16.0, 1.05, 35.0 / 32.0}) {
    const OddTau7 p(r);
    EXPECT_EQ(p.mid_velocity_ratio(), r);
    for (double tau : taus(200)) {
      expect_same(p.at(tau), cf::tau7(r, tau), 1e-12,
                  "r " + std::to_string(r) + " tau " + std::to_string(tau));
    }
  }
}

TEST(TauPolynomialsOddTau7, MeetsTheBoundaryConditionsForEveryRatio) {
  for (double r : {0.0, 0.25, 0.7, 15.0 / 16.0, 1.0, 1.05, 35.0 / 32.0}) {
    const OddTau7 p(r);
    const Derivatives start = p.at(-1.0);
    const Derivatives end = p.at(1.0);
    EXPECT_NEAR(start.value, 0.0, 1e-12) << r;
    EXPECT_NEAR(start.d1, 0.0, 1e-12) << r;
    EXPECT_NEAR(start.d2, 0.0, 1e-12) << r;
    EXPECT_NEAR(end.value, 1.0, 1e-12) << r;
    EXPECT_NEAR(end.d1, 0.0, 1e-12) << r;
    EXPECT_NEAR(end.d2, 0.0, 1e-12) << r;
    // eqs 4 and 5: halfway at tau = 0 with mid velocity b.
    EXPECT_NEAR(p.at(0.0).value, 0.5, 1e-15);
    EXPECT_NEAR(p.at(0.0).d1, r, 1e-15);
    EXPECT_NEAR(p.at(0.0).d2, 0.0, 1e-15);
  }
}

TEST(TauPolynomialsOddTau7, DefaultIsTheMinimumJerkRatioAndEqualsMinJerk) {
  EXPECT_EQ(OddTau7().mid_velocity_ratio(), 15.0 / 16.0);
  EXPECT_EQ(OddTau7::kMinimumJerkRatio, 15.0 / 16.0);
  const OddTau7 p;
  for (double tau : taus(400)) {
    const Derivatives a = p.at(tau);
    const cf::Scalar b = cf::min_jerk_tau(tau);
    expect_same(a, b, 1e-12, "tau " + std::to_string(tau));
  }
}

TEST(TauPolynomialsOddTau7, DerivativesMatchFiniteDifferences) {
  for (double r : {0.0, 0.7, 15.0 / 16.0, 1.05, 35.0 / 32.0}) {
    const OddTau7 p(r);
    for (double tau : taus(40)) {
      expect_differences([&p](double x) { return p.at(x); }, tau,
                         "r " + std::to_string(r) + " tau " + std::to_string(tau));
    }
  }
}

TEST(TauPolynomialsOddTau7, MonotonicExactlyForRatiosUpTo35Over32) {
  EXPECT_EQ(OddTau7::kMaxMonotonicRatio, 35.0 / 32.0);
  for (double r : {0.0, 0.5, 15.0 / 16.0, 35.0 / 32.0}) {
    const OddTau7 p(r);
    for (double tau : taus(2000)) EXPECT_GE(p.at(tau).d1, -1e-15) << "r " << r << " tau " << tau;
  }
  // Just above the limit the velocity reverses near the ends (p' = w^2 (r + k tau^2) with
  // r + k < 0); just below zero it reverses in the middle.
  const OddTau7 over(35.0 / 32.0 + 0.05);
  double min_over = 0.0;
  for (double tau : taus(2000)) min_over = std::min(min_over, over.at(tau).d1);
  EXPECT_LT(min_over, 0.0);
  EXPECT_LT(OddTau7(-0.05).at(0.0).d1, 0.0);
}

TEST(TauPolynomialsOddTau7, JerkParameterIsSmallestAtTheMinimumJerkRatio) {
  // Amirabdollahian eq 10 minimised at eq 11, by numerical quadrature of the library's p'''.
  auto j_param = [](double r) {
    const OddTau7 p(r);
    return cf::simpson([&p](double tau) { return p.at(tau).d3 * p.at(tau).d3; }, {-1.0, 1.0},
                       10000);
  };
  const double best = j_param(15.0 / 16.0);
  EXPECT_TRUE(cf::near(best, cf::tau7_jerk_param(15.0 / 16.0), 1e-10));
  EXPECT_TRUE(cf::near(best, 720.0 / 32.0, 1e-10));  // 720 D^2 / T^5 at T = 2, D = 1
  for (double r : {0.0, 0.5, 0.9, 0.95, 1.0, 35.0 / 32.0}) {
    EXPECT_TRUE(cf::near(j_param(r), cf::tau7_jerk_param(r), 1e-10)) << r;
    EXPECT_GT(j_param(r), best) << r;
  }
}

TEST(TauPolynomialsLift, IsAmirabdollahianEquation12) {
  for (double tau : taus(200))
    expect_same(lift_shape(tau), cf::lift(tau), 1e-12, std::to_string(tau));
}

TEST(TauPolynomialsLift, PeaksAtOneInTheMiddleAndRestsAtZeroAtTheEnds) {
  EXPECT_EQ(lift_shape(0.0).value, 1.0);
  EXPECT_EQ(lift_shape(0.0).d1, 0.0);
  for (double tau : {-1.0, 1.0}) {
    const Derivatives l = lift_shape(tau);
    EXPECT_EQ(l.value, 0.0);
    EXPECT_EQ(l.d1, 0.0);
    EXPECT_EQ(l.d2, 0.0);
  }
  for (double tau : taus(400)) {
    EXPECT_GE(lift_shape(tau).value, 0.0);
    EXPECT_LE(lift_shape(tau).value, 1.0);
  }
}

TEST(TauPolynomialsLift, DerivativesMatchFiniteDifferences) {
  for (double tau : taus(40)) expect_differences(lift_shape, tau, std::to_string(tau));
}

TEST(TauPolynomialsChainRule, ThroughTimeMapMatchesTheComposedFunction) {
  // f(tau) = tau^4 with tau(t) = 0.3 + 0.8 t - 0.5 t^2 + 0.2 t^3: compose by hand and compare
  // with the chain rule, and with finite differences of the composition.
  auto tau_of = [](double t) { return 0.3 + t * (0.8 + t * (-0.5 + 0.2 * t)); };
  auto f = [](double x) {
    return Derivatives{x * x * x * x, 4.0 * x * x * x, 12.0 * x * x, 24.0 * x};
  };
  auto state = [&](double t) {
    TauState s;
    s.tau = tau_of(t);
    s.rate = 0.8 - 1.0 * t + 0.6 * t * t;
    s.rate2 = -1.0 + 1.2 * t;
    s.rate3 = 1.2;
    return s;
  };
  auto composed = [&](double t) { return through_time_map(f(tau_of(t)), state(t)); };
  for (double t : {-0.5, 0.0, 0.4, 1.0, 1.7}) {
    const Derivatives g = composed(t);
    EXPECT_DOUBLE_EQ(g.value, std::pow(tau_of(t), 4));
    const double h = 1e-5;
    EXPECT_TRUE(cf::near(g.d1, (composed(t + h).value - composed(t - h).value) / (2 * h), 1e-8));
    EXPECT_TRUE(cf::near(g.d2, (composed(t + h).d1 - composed(t - h).d1) / (2 * h), 1e-8));
    EXPECT_TRUE(cf::near(g.d3, (composed(t + h).d2 - composed(t - h).d2) / (2 * h), 1e-8));
  }
  // An exact case: f = tau^2 with tau = 3 t: d/dt = 18 t, d2 = 18, d3 = 0.
  TauState s;
  s.tau = 3.0 * 0.5;
  s.rate = 3.0;
  const Derivatives g = through_time_map({s.tau * s.tau, 2.0 * s.tau, 2.0, 0.0}, s);
  EXPECT_DOUBLE_EQ(g.d1, 18.0 * 0.5);
  EXPECT_DOUBLE_EQ(g.d2, 18.0);
  EXPECT_DOUBLE_EQ(g.d3, 0.0);
}

}  // namespace
}  // namespace bead::engine
