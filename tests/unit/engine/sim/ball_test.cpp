#include "engine/sim/ball.hpp"

#include <gtest/gtest.h>

namespace bead::engine {
namespace {

TEST(Ball, FlightIsP0PlusV0TPlusHalfGTSquared) {
  BallConfig config;
  config.position = Eigen::Vector3d(1.5, -0.4, 0.3);
  config.velocity = Eigen::Vector3d(-2.0, 0.5, 3.0);
  Ball ball(config);
  const Eigen::Vector3d far_hand(100.0, 100.0, 100.0);
  for (int i = 1; i <= 1000; ++i) {  // 1 s at 1 kHz
    ball.step(0.001, far_hand);
    const double t = i * 0.001;
    const Eigen::Vector3d expected =
        config.position + config.velocity * t + 0.5 * t * t * config.gravity;
    ASSERT_LT((ball.position() - expected).norm(), 1e-3) << t;  // the bound
    ASSERT_LT((ball.position() - expected).norm(), 1e-9) << t;  // and in fact exact
    ASSERT_LT((ball.velocity() - (config.velocity + config.gravity * t)).norm(), 1e-9) << t;
  }
  EXPECT_FALSE(ball.caught());
  EXPECT_NEAR(ball.t_s(), 1.0, 1e-12);
}

TEST(Ball, IsCaughtWithinTheHandRadiusAndThenMovesWithTheHand) {
  BallConfig config;
  config.position = Eigen::Vector3d(1.0, 0.0, 0.0);
  config.velocity = Eigen::Vector3d(-1.0, 0.0, 0.0);
  config.gravity = Eigen::Vector3d::Zero();
  config.catch_radius_m = 0.05;
  Ball ball(config);
  const Eigen::Vector3d hand(0.2, 0.0, 0.0);
  int steps = 0;
  while (!ball.caught() && steps < 2000) {
    ball.step(0.001, hand);
    ++steps;
  }
  ASSERT_TRUE(ball.caught());
  // 0.75 m at 1 m/s: caught after 0.75 s, as it crosses 0.25 m.
  EXPECT_NEAR(ball.caught_at_s(), 0.75, 0.0011);
  const Eigen::Vector3d moved(0.25, 0.1, 0.0);
  ball.step(0.001, moved);
  EXPECT_EQ(ball.position(), moved);
  EXPECT_TRUE(ball.caught());
}

}  // namespace
}  // namespace bead::engine
