#include "engine/therapy/movement_schedule.hpp"

#include <gtest/gtest.h>

#include "demo_plan.hpp"

namespace bead::engine {
namespace {

using bead::testing::demo_plan;

TEST(MovementSchedule, ExpandsTargetsReturnsAndRepetitions) {
  const auto s = MovementSchedule::from_plan(demo_plan());
  ASSERT_EQ(s.movements.size(), 8u);
  EXPECT_EQ(s.movements[0].path.end(), Eigen::Vector3d(0.12, 0, 0));
  EXPECT_TRUE(s.movements[1].is_return);
  EXPECT_EQ(s.movements[1].path.end(), Eigen::Vector3d::Zero());
  EXPECT_EQ(s.movements[2].path.start(), Eigen::Vector3d::Zero());
  EXPECT_EQ(s.movements[2].path.end(), Eigen::Vector3d(0, 0.1, 0.05));
  EXPECT_EQ(s.movements[4].repetition, 1);
  // Each movement is preceded by its rest; the last one is followed by a settling rest.
  EXPECT_DOUBLE_EQ(s.movements[0].start_s, 0.5);
  EXPECT_DOUBLE_EQ(s.movements[1].start_s, 2.5);
  EXPECT_DOUBLE_EQ(s.movements[0].end_s, s.movements[1].start_s);
  EXPECT_DOUBLE_EQ(s.duration_s, 8 * 2.0 + 0.5);
  EXPECT_DOUBLE_EQ(s.movements.back().end_s, s.duration_s);
}

TEST(MovementSchedule, WithoutReturnEachRepetitionStartsFromTheStart) {
  Plan plan = demo_plan();
  plan.exercises[0].return_to_start = false;
  const auto s = MovementSchedule::from_plan(plan);
  // t1, t2, back to start, t1, t2.
  ASSERT_EQ(s.movements.size(), 5u);
  EXPECT_EQ(s.movements[1].path.start(), Eigen::Vector3d(0.12, 0, 0));
  EXPECT_TRUE(s.movements[2].is_return);
  EXPECT_EQ(s.movements[2].path.end(), Eigen::Vector3d::Zero());
}

TEST(MovementSchedule, MovementAtFindsTheWindow) {
  const auto s = MovementSchedule::from_plan(demo_plan());
  EXPECT_EQ(s.movement_at(0.0, 0), -1);
  EXPECT_EQ(s.movement_at(0.5, 0), 0);
  EXPECT_EQ(s.movement_at(2.2, 0), 0);  // the rest after a movement belongs to its trial
  EXPECT_EQ(s.movement_at(2.5, 0), 1);
  EXPECT_EQ(s.movement_at(s.duration_s - 1e-6, 3), 7);
  EXPECT_EQ(s.movement_at(s.duration_s, 0), 8);
}

}  // namespace
}  // namespace bead::engine

namespace bead::engine {
namespace {

// Amirabdollahian eqs 24-27: with tau = a t^2 + b t - 1 the bead leaves at d tau/dt = b, so its
// initial acceleration is p''(tau = -1) b^2 = 0 but its speed rises faster than on the linear map.
TEST(MovementSchedule, MovementsFollowTheExerciseTimeMap) {
  Plan plan = bead::testing::demo_plan();
  plan.exercises[0].time_map = {TimeMapKind::quadratic, 4.0 / plan.exercises[0].duration_s};
  const auto quadratic = MovementSchedule::from_plan(plan);
  const auto linear = MovementSchedule::from_plan(bead::testing::demo_plan());
  const Movement& q = quadratic.movements[0];
  const Movement& l = linear.movements[0];
  EXPECT_EQ(q.path.end(), l.path.end());
  const double d = q.path.duration_s();
  EXPECT_GT(q.path.at(0.25 * d).velocity.norm(), 1.2 * l.path.at(0.25 * d).velocity.norm());
  EXPECT_LT((q.path.at(d).position - l.path.end()).norm(), 1e-12);
  EXPECT_LT(q.path.at(d).velocity.norm(), 1e-12);
}

}  // namespace
}  // namespace bead::engine
