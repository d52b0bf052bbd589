#include "engine/control/bead_spring.hpp"

#include <gtest/gtest.h>

namespace bead::engine {
namespace {

TEST(BeadSpring, SpringAndDamperPullTheHandTowardTheBead) {
  BeadSpringConfig config;
  config.stiffness_n_per_m = 1000.0;
  config.damping_ns_per_m = 40.0;
  TrajectoryPoint bead;
  bead.position = Eigen::Vector3d(0.10, 0.02, -0.01);
  bead.velocity = Eigen::Vector3d(0.3, 0.0, 0.1);
  DeviceState hand;
  hand.position = Eigen::Vector3d(0.09, 0.03, -0.01);
  hand.velocity = Eigen::Vector3d(0.2, 0.1, 0.1);
  const Eigen::Vector3d f = bead_spring_force(config, bead, hand);
  const Eigen::Vector3d expected(1000.0 * 0.01 + 40.0 * 0.1, 1000.0 * -0.01 + 40.0 * -0.1, 0.0);
  EXPECT_LT((f - expected).norm(), 1e-12);
}

TEST(BeadSpring, ZeroWhenTheHandIsOnTheBead) {
  TrajectoryPoint bead;
  bead.position = Eigen::Vector3d(0.1, 0.2, 0.0);
  bead.velocity = Eigen::Vector3d(0.3, 0.0, 0.0);
  DeviceState hand;
  hand.position = bead.position;
  hand.velocity = bead.velocity;
  EXPECT_EQ(bead_spring_force(BeadSpringConfig{}, bead, hand), Eigen::Vector3d::Zero());
}

TEST(BeadSpring, AssistanceScalesBothTermsAndIsClampedToZeroOne) {
  TrajectoryPoint bead;
  bead.position = Eigen::Vector3d(0.01, 0.0, 0.0);
  bead.velocity = Eigen::Vector3d(0.0, 0.1, 0.0);
  const DeviceState hand;
  BeadSpringConfig full;
  BeadSpringConfig part = full;
  part.assistance = 0.25;
  const Eigen::Vector3d f_full = bead_spring_force(full, bead, hand);
  EXPECT_LT((bead_spring_force(part, bead, hand) - 0.25 * f_full).norm(), 1e-12);
  part.assistance = 0.0;
  EXPECT_EQ(bead_spring_force(part, bead, hand), Eigen::Vector3d::Zero());
  part.assistance = 3.0;
  EXPECT_LT((bead_spring_force(part, bead, hand) - f_full).norm(), 1e-12);
  part.assistance = -1.0;
  EXPECT_EQ(bead_spring_force(part, bead, hand), Eigen::Vector3d::Zero());
}

}  // namespace
}  // namespace bead::engine
