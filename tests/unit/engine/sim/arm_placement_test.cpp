#include "engine/sim/arm_placement.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

namespace bead::engine {
namespace {

const Eigen::Vector3d kShoulder(-0.35, 0.15, 0.20);
const Eigen::Vector3d kDownOut(0.0, 0.5, -1.0);

TEST(ArmPlacement, ReachableTargetKeepsSegmentLengthsAndPutsTheWristOnIt) {
  const Eigen::Vector3d target(0.05, -0.02, -0.03);
  const ArmPlacement p = place_two_link_arm(kShoulder, target, 0.30, 0.33, kDownOut);
  EXPECT_TRUE(p.reached);
  EXPECT_EQ(p.wrist, target);
  EXPECT_NEAR((p.elbow - p.shoulder).norm(), 0.30, 1e-12);
  EXPECT_NEAR((p.wrist - p.elbow).norm(), 0.33, 1e-12);
  // The elbow bends toward the hint, and the axis is normal to the arm's plane.
  const Eigen::Vector3d axis = (target - kShoulder).normalized();
  const Eigen::Vector3d offset = (p.elbow - kShoulder) - (p.elbow - kShoulder).dot(axis) * axis;
  EXPECT_GT(offset.dot(kDownOut), 0.0);
  EXPECT_NEAR(p.elbow_axis.norm(), 1.0, 1e-12);
  EXPECT_NEAR(p.elbow_axis.dot(p.elbow - p.shoulder), 0.0, 1e-12);
  EXPECT_NEAR(p.elbow_axis.dot(p.wrist - p.elbow), 0.0, 1e-12);
}

TEST(ArmPlacement, OutOfReachStretchesTheArmAlongTheRay) {
  const Eigen::Vector3d target = kShoulder + Eigen::Vector3d(1.0, 0.0, 0.0);
  const ArmPlacement p = place_two_link_arm(kShoulder, target, 0.30, 0.33, kDownOut);
  EXPECT_FALSE(p.reached);
  EXPECT_LT((p.wrist - (kShoulder + Eigen::Vector3d(0.63, 0.0, 0.0))).norm(), 1e-12);
  EXPECT_LT((p.elbow - (kShoulder + Eigen::Vector3d(0.30, 0.0, 0.0))).norm(), 1e-6);
  EXPECT_NEAR(p.elbow_axis.norm(), 1.0, 1e-12);
}

TEST(ArmPlacement, TooCloseFoldsTheArmCompletely) {
  const ArmPlacement p = place_two_link_arm(kShoulder, kShoulder + Eigen::Vector3d(0.0, 0.0, -0.01),
                                            0.30, 0.33, kDownOut);
  EXPECT_FALSE(p.reached);
  EXPECT_NEAR((p.wrist - kShoulder).norm(), 0.03, 1e-12);
  EXPECT_NEAR((p.elbow - p.shoulder).norm(), 0.30, 1e-9);
  EXPECT_NEAR((p.wrist - p.elbow).norm(), 0.33, 1e-9);
}

TEST(ArmPlacement, HintAlongTheArmFallsBackToAnotherDirection) {
  const Eigen::Vector3d target = kShoulder + Eigen::Vector3d(0.0, 0.0, -0.45);
  const ArmPlacement p =
      place_two_link_arm(kShoulder, target, 0.30, 0.33, Eigen::Vector3d(0.0, 0.0, -1.0));
  EXPECT_TRUE(p.reached);
  EXPECT_NEAR((p.elbow - p.shoulder).norm(), 0.30, 1e-12);
  EXPECT_NEAR((p.wrist - p.elbow).norm(), 0.33, 1e-12);
  EXPECT_TRUE(p.elbow.allFinite());
}

}  // namespace
}  // namespace bead::engine
