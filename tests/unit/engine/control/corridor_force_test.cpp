#include "engine/control/corridor_force.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "allocation_counter.hpp"

namespace bead::engine {
namespace {

const Eigen::Vector3d kPath(0.1, -0.05, 0.02);
const Eigen::Vector3d kOut = Eigen::Vector3d(0.6, 0.0, 0.8);  // unit, from the path outward

CorridorConfig config() {
  CorridorConfig c;
  c.corridor_m = 0.02;
  c.stiffness_n_per_m = 1000.0;
  c.damping_ns_per_m = 40.0;
  c.assistance = 1.0;
  return c;
}

Eigen::Vector3d at_rest(const CorridorConfig& c, double r) {
  return corridor_force(c, kPath, kPath + r * kOut, Eigen::Vector3d::Zero());
}

TEST(CorridorForce, ExactlyZeroInsideTheCorridorAndOnItsEdge) {
  const CorridorConfig c = config();
  const Eigen::Vector3d fast(0.5, -0.3, 0.2);
  for (const double r : {0.0, 0.005, 0.0199, 0.02}) {
    EXPECT_EQ(corridor_force(c, kPath, kPath + r * kOut, fast), Eigen::Vector3d::Zero()) << r;
    EXPECT_EQ(corridor_force(c, kPath, kPath + r * kOut, 0.4 * kOut), Eigen::Vector3d::Zero());
  }
  // The edge exactly, along an axis so that |d| == corridor_m without rounding.
  CorridorConfig quarter = c;
  quarter.corridor_m = 0.25;
  const Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  EXPECT_EQ(corridor_force(quarter, origin, Eigen::Vector3d(0.25, 0.0, 0.0), fast),
            Eigen::Vector3d::Zero());
}

TEST(CorridorForce, OutsideASpringOnTheDepthPullsTowardThePath) {
  const CorridorConfig c = config();
  for (const double r : {0.021, 0.03, 0.1}) {
    const Eigen::Vector3d f = at_rest(c, r);
    EXPECT_LT(f.dot(kOut), 0.0) << r;
    EXPECT_NEAR(f.norm(), 1000.0 * (r - 0.02), 1e-9) << r;
    EXPECT_LT((f + 1000.0 * (r - 0.02) * kOut).norm(), 1e-9) << r;  // along -d
  }
}

TEST(CorridorForce, OutwardVelocityAddsDamping) {
  const CorridorConfig c = config();
  const double r = 0.03;
  const Eigen::Vector3d hand = kPath + r * kOut;
  const Eigen::Vector3d sideways(0.8, 0.0, -0.6);  // perpendicular to kOut
  const Eigen::Vector3d v = 0.2 * kOut + 0.5 * sideways;
  const Eigen::Vector3d f = corridor_force(c, kPath, hand, v);
  const Eigen::Vector3d expected = -(1000.0 * (r - 0.02) + 40.0 * 0.2) * kOut;
  EXPECT_LT((f - expected).norm(), 1e-9);
}

TEST(CorridorForce, InwardOrSidewaysVelocityAddsNoDamping) {
  const CorridorConfig c = config();
  const Eigen::Vector3d hand = kPath + 0.03 * kOut;
  const Eigen::Vector3d spring = at_rest(c, 0.03);
  EXPECT_LT((corridor_force(c, kPath, hand, -0.3 * kOut) - spring).norm(), 1e-12);
  EXPECT_LT((corridor_force(c, kPath, hand, Eigen::Vector3d(0.8, 0.0, -0.6)) - spring).norm(),
            1e-12);
}

TEST(CorridorForce, NeverPointsAwayFromThePath) {
  const CorridorConfig c = config();
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d d(0.05 * std::sin(0.3 * i), 0.04 * std::cos(0.7 * i), 0.001 * i - 0.1);
    const Eigen::Vector3d v(std::cos(1.3 * i), std::sin(0.9 * i), 0.5 * std::sin(2.1 * i));
    EXPECT_LE(corridor_force(c, kPath, kPath + d, v).dot(d), 0.0) << i;
  }
}

TEST(CorridorForce, AssistanceScalesTheForceAndZeroTurnsItOff) {
  CorridorConfig c = config();
  const Eigen::Vector3d hand = kPath + 0.05 * kOut;
  const Eigen::Vector3d v = 0.1 * kOut;
  const Eigen::Vector3d full = corridor_force(c, kPath, hand, v);
  c.assistance = 0.4;
  EXPECT_LT((corridor_force(c, kPath, hand, v) - 0.4 * full).norm(), 1e-12);
  c.assistance = 0.0;
  EXPECT_EQ(corridor_force(c, kPath, hand, v), Eigen::Vector3d::Zero());
  c.assistance = -1.0;
  EXPECT_EQ(corridor_force(c, kPath, hand, v), Eigen::Vector3d::Zero());
  c.assistance = 2.0;
  EXPECT_LT((corridor_force(c, kPath, hand, v) - full).norm(), 1e-12);
}

TEST(CorridorForce, ContinuousAtTheEdgeAtRest) {
  const CorridorConfig c = config();
  for (const double eps : {1e-6, 1e-9, 1e-12}) {
    EXPECT_LE(at_rest(c, 0.02 + eps).norm(), 1000.0 * eps * (1.0 + 1e-3) + 1e-12) << eps;
  }
  EXPECT_EQ(at_rest(c, 0.02 - 1e-9), Eigen::Vector3d::Zero());
}

TEST(CorridorForce, NegativeGainsCannotPushOutward) {
  CorridorConfig c = config();
  c.stiffness_n_per_m = -1000.0;
  c.damping_ns_per_m = -40.0;
  EXPECT_EQ(corridor_force(c, kPath, kPath + 0.05 * kOut, 0.2 * kOut), Eigen::Vector3d::Zero());
  c = config();
  c.corridor_m = -0.01;  // no corridor: the spring acts from the path itself
  EXPECT_LT((at_rest(c, 0.01) + 10.0 * kOut).norm(), 1e-9);
}

TEST(CorridorForce, NonFiniteInputGivesZero) {
  const CorridorConfig c = config();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const Eigen::Vector3d hand = kPath + 0.05 * kOut;
  const Eigen::Vector3d zero = Eigen::Vector3d::Zero();
  EXPECT_EQ(corridor_force(c, kPath, Eigen::Vector3d(nan, 0.0, 0.0), zero), zero);
  EXPECT_EQ(corridor_force(c, Eigen::Vector3d(0.0, inf, 0.0), hand, zero), zero);
  EXPECT_EQ(corridor_force(c, kPath, hand, Eigen::Vector3d(0.0, 0.0, nan)), zero);
  CorridorConfig bad = c;
  bad.assistance = nan;
  EXPECT_EQ(corridor_force(bad, kPath, hand, zero), zero);
}

TEST(CorridorForce, AllocatesNothing) {
  const CorridorConfig c = config();
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  long allocations = -1;
  {
    const bead::testing::ScopedAllocationCount count;
    for (int i = 0; i < 10000; ++i) {
      const Eigen::Vector3d hand = kPath + (1e-5 * i) * kOut;
      sum += corridor_force(c, kPath, hand, Eigen::Vector3d(0.1, std::sin(0.01 * i), 0.0));
    }
    allocations = count.count();
  }
  EXPECT_EQ(allocations, 0);
  EXPECT_TRUE(sum.allFinite());
  EXPECT_GT(sum.norm(), 0.0);
}

}  // namespace
}  // namespace bead::engine
