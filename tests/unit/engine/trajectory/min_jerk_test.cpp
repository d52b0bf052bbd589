#include "engine/trajectory/min_jerk.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace bead::engine {
namespace {

MinJerk reach() {
  MinJerk m;
  m.from = Eigen::Vector3d(0.01, -0.02, 0.03);
  m.to = Eigen::Vector3d(0.13, 0.07, -0.05);
  m.duration_s = 1.5;
  return m;
}

TEST(MinJerk, BoundaryConditionsAreExact) {
  const MinJerk m = reach();
  const TrajectoryPoint start = m.at(0.0);
  const TrajectoryPoint end = m.at(m.duration_s);
  EXPECT_EQ(start.position, m.from);
  EXPECT_EQ(end.position, m.to);
  EXPECT_LT(start.velocity.norm(), 1e-12);
  EXPECT_LT(start.acceleration.norm(), 1e-12);
  EXPECT_LT(end.velocity.norm(), 1e-12);
  EXPECT_LT(end.acceleration.norm(), 1e-12);

  // Just inside the interval the velocity and acceleration vanish continuously.
  const TrajectoryPoint near_start = m.at(1e-9);
  const TrajectoryPoint near_end = m.at(m.duration_s - 1e-9);
  EXPECT_LT(near_start.velocity.norm(), 1e-12);
  EXPECT_LT(near_start.acceleration.norm(), 1e-6);
  EXPECT_LT(near_end.velocity.norm(), 1e-12);
  EXPECT_LT(near_end.acceleration.norm(), 1e-6);
}

TEST(MinJerk, MidpointIsHalfway) {
  const MinJerk m = reach();
  const TrajectoryPoint mid = m.at(0.5 * m.duration_s);
  EXPECT_LT((mid.position - 0.5 * (m.from + m.to)).norm(), 1e-15);
  // Symmetric bell: zero acceleration at the midpoint.
  EXPECT_LT(mid.acceleration.norm(), 1e-12);
}

TEST(MinJerk, PeakSpeedIs1875DistanceOverDurationAtMidpoint) {
  const MinJerk m = reach();
  const double d = (m.to - m.from).norm();
  const double expected = 1.875 * d / m.duration_s;
  EXPECT_NEAR(m.at(0.5 * m.duration_s).velocity.norm(), expected, 1e-12);
  double peak = 0.0;
  double peak_t = 0.0;
  for (int i = 0; i <= 3000; ++i) {
    const double t = m.duration_s * i / 3000.0;
    const double v = m.at(t).velocity.norm();
    if (v > peak) {
      peak = v;
      peak_t = t;
    }
  }
  EXPECT_NEAR(peak, expected, 1e-12);
  EXPECT_NEAR(peak_t, 0.5 * m.duration_s, 1e-9);
}

TEST(MinJerk, MovesAlongTheStraightLine) {
  const MinJerk m = reach();
  const Eigen::Vector3d dir = (m.to - m.from).normalized();
  for (int i = 0; i <= 100; ++i) {
    const TrajectoryPoint p = m.at(m.duration_s * i / 100.0);
    const Eigen::Vector3d rel = p.position - m.from;
    EXPECT_LT((rel - rel.dot(dir) * dir).norm(), 1e-15);
    EXPECT_LT(p.velocity.cross(dir).norm(), 1e-14);
  }
}

TEST(MinJerk, DerivativesMatchFiniteDifferences) {
  const MinJerk m = reach();
  const double h = 1e-5;
  for (int i = 1; i < 50; ++i) {
    const double t = m.duration_s * i / 50.0;
    const TrajectoryPoint p = m.at(t);
    const TrajectoryPoint lo = m.at(t - h);
    const TrajectoryPoint hi = m.at(t + h);
    const Eigen::Vector3d v_fd = (hi.position - lo.position) / (2 * h);
    const Eigen::Vector3d a_fd = (hi.velocity - lo.velocity) / (2 * h);
    const Eigen::Vector3d j_fd = (hi.acceleration - lo.acceleration) / (2 * h);
    EXPECT_LT((p.velocity - v_fd).norm(), 1e-8) << "t=" << t;
    EXPECT_LT((p.acceleration - a_fd).norm(), 1e-7) << "t=" << t;
    EXPECT_LT((p.jerk - j_fd).norm(), 1e-6) << "t=" << t;
  }
}

TEST(MinJerk, JerkCostMatchesNumericalIntegral) {
  const MinJerk m = reach();
  // Composite Simpson on |jerk|^2 (a quartic in t: Simpson is exact up to rounding).
  const int n = 2000;
  const double h = m.duration_s / n;
  double sum = 0.0;
  for (int i = 0; i <= n; ++i) {
    // Evaluate the end points just inside the interval: outside it the movement rests.
    const double t = std::clamp(i * h, 1e-12, m.duration_s - 1e-12);
    const double w = (i == 0 || i == n) ? 1.0 : (i % 2 == 1 ? 4.0 : 2.0);
    sum += w * m.at(t).jerk.squaredNorm();
  }
  const double numeric = sum * h / 3.0;
  const double d2 = (m.to - m.from).squaredNorm();
  const double tf = m.duration_s;
  EXPECT_NEAR(m.jerk_cost(), 720.0 * d2 / std::pow(tf, 5), 1e-12);
  EXPECT_NEAR(m.jerk_cost() / numeric, 1.0, 1e-9);
}

TEST(MinJerk, RestsOutsideTheInterval) {
  const MinJerk m = reach();
  for (double t : {-10.0, -1e-9, -0.0}) {
    const TrajectoryPoint p = m.at(t);
    EXPECT_EQ(p.position, m.from);
    EXPECT_EQ(p.velocity, Eigen::Vector3d::Zero());
    EXPECT_EQ(p.acceleration, Eigen::Vector3d::Zero());
    EXPECT_EQ(p.jerk, Eigen::Vector3d::Zero());
  }
  for (double t : {m.duration_s, m.duration_s + 1e-9, 100.0}) {
    const TrajectoryPoint p = m.at(t);
    EXPECT_EQ(p.position, m.to);
    EXPECT_EQ(p.velocity, Eigen::Vector3d::Zero());
    EXPECT_EQ(p.acceleration, Eigen::Vector3d::Zero());
    EXPECT_EQ(p.jerk, Eigen::Vector3d::Zero());
  }
}

TEST(MinJerk, ZeroDistanceStaysPut) {
  MinJerk m;
  m.from = m.to = Eigen::Vector3d(0.1, 0.2, 0.3);
  EXPECT_EQ(m.jerk_cost(), 0.0);
  EXPECT_EQ(m.at(0.4).position, m.from);
  EXPECT_EQ(m.at(0.4).velocity, Eigen::Vector3d::Zero());
}

TEST(MinJerk, NonPositiveDurationIsAStep) {
  MinJerk m;
  m.to = Eigen::Vector3d(0.1, 0.0, 0.0);
  m.duration_s = 0.0;
  EXPECT_EQ(m.at(-0.1).position, m.from);
  EXPECT_EQ(m.at(0.0).position, m.to);
  EXPECT_TRUE(std::isinf(m.jerk_cost()));
}

}  // namespace
}  // namespace bead::engine
