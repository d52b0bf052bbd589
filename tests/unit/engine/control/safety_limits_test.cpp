#include "engine/control/safety_limits.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

namespace bead::engine {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
const double kNaN = std::nan("");

DeviceState at_rest() {
  return DeviceState{};
}

DeviceState moving(const Eigen::Vector3d& v) {
  DeviceState s;
  s.velocity = v;
  return s;
}

// The default device's: 100 N, 1 m/s.
SafetyLimits device_limits() {
  return device_safety_limits(RobotConfig{});
}

TEST(SafetyLimits, PassesASmallForceUnchanged) {
  const Eigen::Vector3d f(10.0, -5.0, 3.0);
  const SafeCommand c = apply_safety_limits(device_limits(), at_rest(), f);
  EXPECT_EQ(c.force_n, f);
  EXPECT_EQ(c.flags, 0u);
  EXPECT_DOUBLE_EQ(c.requested_force_n, f.norm());
}

TEST(SafetyLimits, CapsTheMagnitudeKeepingTheDirection) {
  SafetyLimits limits = device_limits();
  limits.force_cap_n = 40.0;
  const Eigen::Vector3d f(300.0, 400.0, 0.0);
  const SafeCommand c = apply_safety_limits(limits, at_rest(), f);
  EXPECT_EQ(c.flags, static_cast<unsigned>(kForceClamped));
  EXPECT_NEAR(c.force_n.norm(), 40.0, 1e-9);
  EXPECT_LE(c.force_n.norm(), 40.0);
  EXPECT_LT((c.force_n.normalized() - f.normalized()).norm(), 1e-12);
  EXPECT_DOUBLE_EQ(c.requested_force_n, 500.0);
}

TEST(SafetyLimits, TheDeviceLimitsAreTheRobotsCaps) {
  RobotConfig robot;
  robot.force_cap_n = 80.0;
  robot.speed_cap_m_per_s = 0.5;
  const SafetyLimits limits = device_safety_limits(robot);
  EXPECT_EQ(limits.force_cap_n, 80.0);
  EXPECT_EQ(limits.speed_cap_m_per_s, 0.5);
}

// Whatever the device's cap is set to.
TEST(SafetyLimits, NeverAboveTheHardwareCap) {
  RobotConfig robot;
  robot.force_cap_n = 1000.0;
  const SafeCommand c =
      apply_safety_limits(device_safety_limits(robot), at_rest(), Eigen::Vector3d(0, 0, 900));
  EXPECT_LE(c.force_n.norm(), 250.0);
  EXPECT_NE(c.flags & kForceClamped, 0u);
}

TEST(SafetyLimits, NonFiniteRequestsGiveZeroForce) {
  for (const Eigen::Vector3d& f :
       {Eigen::Vector3d(kNaN, 0, 0), Eigen::Vector3d(0, kInf, 0), Eigen::Vector3d(1, 2, -kInf),
        Eigen::Vector3d(kNaN, kNaN, kNaN)}) {
    const SafeCommand c = apply_safety_limits(device_limits(), at_rest(), f);
    EXPECT_EQ(c.force_n, Eigen::Vector3d::Zero());
    EXPECT_NE(c.flags & kForceClamped, 0u);
  }
}

TEST(SafetyLimits, NonFiniteVelocityGivesZeroForce) {
  const SafeCommand c =
      apply_safety_limits(device_limits(), moving({kNaN, 0, 0}), Eigen::Vector3d(10, 0, 0));
  EXPECT_EQ(c.force_n, Eigen::Vector3d::Zero());
  EXPECT_NE(c.flags & kSpeedLimited, 0u);
}

TEST(SafetyLimits, NonsenseLimitsAreTreatedAsZero) {
  SafetyLimits limits = device_limits();
  limits.force_cap_n = kNaN;
  EXPECT_EQ(apply_safety_limits(limits, at_rest(), Eigen::Vector3d(1, 0, 0)).force_n,
            Eigen::Vector3d::Zero());
  limits.force_cap_n = -5.0;
  EXPECT_EQ(apply_safety_limits(limits, at_rest(), Eigen::Vector3d(1, 0, 0)).force_n,
            Eigen::Vector3d::Zero());
}

TEST(SafetyLimits, CapNeverExceededForRandomAndHugeInputs) {
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::uniform_real_distribution<double> exponent(-3.0, 307.0);
  std::uniform_real_distribution<double> cap(0.0, 300.0);
  for (int i = 0; i < 100000; ++i) {
    RobotConfig robot;
    robot.force_cap_n = cap(rng);
    const SafetyLimits limits = device_safety_limits(robot);
    const double scale = std::pow(10.0, exponent(rng));
    const Eigen::Vector3d f(unit(rng) * scale, unit(rng) * scale, unit(rng) * scale);
    const Eigen::Vector3d v(unit(rng) * 3.0, unit(rng) * 3.0, unit(rng) * 3.0);
    const SafeCommand c = apply_safety_limits(limits, moving(v), f);
    ASSERT_TRUE(c.force_n.allFinite()) << i;
    ASSERT_LE(c.force_n.norm(), std::min(robot.force_cap_n, 250.0)) << i;
  }
  const double big = std::numeric_limits<double>::max();
  const SafeCommand c =
      apply_safety_limits(device_limits(), at_rest(), Eigen::Vector3d(big, big, -big));
  EXPECT_LE(c.force_n.norm(), 100.0);
  EXPECT_NEAR(c.force_n.norm(), 100.0, 1e-9);
  EXPECT_GT(c.force_n.x(), 0.0);
  EXPECT_LT(c.force_n.z(), 0.0);
}

TEST(SafetyLimits, BelowTheSpeedCapNothingIsBraked) {
  const Eigen::Vector3d f(20.0, 0.0, 0.0);
  const SafeCommand c = apply_safety_limits(device_limits(), moving({0.99, 0, 0}), f);
  EXPECT_EQ(c.force_n, f);
  EXPECT_EQ(c.flags, 0u);
}

TEST(SafetyLimits, AboveTheSpeedCapTheForceOpposesTheMotion) {
  const SafetyLimits limits = device_limits();  // 1 m/s, 200 N s/m
  const Eigen::Vector3d v(1.2, 0.0, 0.0);
  // Pushing along the motion: that component is dropped and the brake acts on the excess.
  SafeCommand c = apply_safety_limits(limits, moving(v), Eigen::Vector3d(30.0, 5.0, 0.0));
  EXPECT_NE(c.flags & kSpeedLimited, 0u);
  EXPECT_NEAR(c.force_n.x(), -200.0 * 0.2, 1e-9);
  EXPECT_NEAR(c.force_n.y(), 5.0, 1e-12);  // sideways command untouched
  // Already pulling back: the brake adds to it.
  c = apply_safety_limits(limits, moving(v), Eigen::Vector3d(-10.0, 0.0, 0.0));
  EXPECT_NEAR(c.force_n.x(), -10.0 - 40.0, 1e-9);
  // The brake grows with the excess speed, and is still capped.
  c = apply_safety_limits(limits, moving({0.0, -5.0, 0.0}), Eigen::Vector3d::Zero());
  EXPECT_GT(c.force_n.y(), 0.0);
  EXPECT_NEAR(c.force_n.norm(), 100.0, 1e-9);
  EXPECT_EQ(c.flags, static_cast<unsigned>(kSpeedLimited | kForceClamped));
}

TEST(SafetyLimits, BrakeIsContinuousAtTheCap) {
  const SafetyLimits limits = device_limits();
  const Eigen::Vector3d f(0.0, 0.0, -20.0);
  const SafeCommand c = apply_safety_limits(limits, moving({1.0 + 1e-9, 0, 0}), f);
  EXPECT_LT((c.force_n - f).norm(), 1e-6);
}

}  // namespace
}  // namespace bead::engine
