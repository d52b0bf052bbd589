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
  // Nominally each movement is its rest and the movement (settling takes a few ticks).
  EXPECT_DOUBLE_EQ(s.movements[0].start_s, 0.5);
  EXPECT_DOUBLE_EQ(s.movements[0].end_s, 0.5 + 1.5);
  EXPECT_DOUBLE_EQ(s.movements[1].start_s, s.movements[0].end_s + 0.5);
  EXPECT_DOUBLE_EQ(s.duration_s, 8 * 2.0);
  EXPECT_DOUBLE_EQ(s.movements.back().end_s, s.duration_s);
  EXPECT_EQ(s.movements[0].option_count(), 1u);
  EXPECT_FALSE(s.movements[1].starts_where_previous_ended);
}

// A continued session: the plan's trials from start_at_trial on, numbered and timed from 0, the
// hand starting where that trial's planned path does.
TEST(MovementSchedule, StartsAtTheTrialThePlanNames) {
  const auto whole = MovementSchedule::from_plan(demo_plan());
  Plan plan = demo_plan();
  plan.start_at_trial = 3;
  const auto rest = MovementSchedule::from_plan(plan);
  ASSERT_EQ(rest.movements.size(), whole.movements.size() - 3);
  EXPECT_EQ(rest.first_trial, 3);
  EXPECT_EQ(rest.plan_trials, 8);
  EXPECT_EQ(rest.home, whole.movements[3].path.start());
  const double shift = whole.movements[3].start_s - whole.movements[3].rest_s;
  for (std::size_t i = 0; i < rest.movements.size(); ++i) {
    const Movement& m = rest.movements[i];
    const Movement& w = whole.movements[i + 3];
    EXPECT_EQ(m.index, static_cast<std::int32_t>(i));
    EXPECT_DOUBLE_EQ(m.start_s, w.start_s - shift);
    EXPECT_EQ(m.path.end(), w.path.end());
    EXPECT_EQ(m.is_return, w.is_return);
  }
  EXPECT_DOUBLE_EQ(rest.duration_s, whole.duration_s - shift);
  // Past the last trial nothing is left out (check_plan refuses such a plan).
  plan.start_at_trial = 8;
  EXPECT_EQ(MovementSchedule::from_plan(plan).movements.size(), 8u);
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

TEST(MovementSchedule, ForkOffersItsTargetsAndItsReturnStartsWhereTheChoiceEnded) {
  Exercise e;
  e.kind = ExerciseKind::fork;
  e.mode = TherapyMode::active_assisted;
  e.targets = {Eigen::Vector3d(0.1, 0.08, 0), Eigen::Vector3d(0.1, -0.08, 0),
               Eigen::Vector3d(0, 0.1, 0)};
  e.return_to_start = true;
  e.repetitions = 2;
  const auto s = MovementSchedule::from_plan(Plan{{e}});
  ASSERT_EQ(s.movements.size(), 4u);
  const Movement& fork = s.movements[0];
  EXPECT_EQ(fork.option_count(), 3u);
  ASSERT_EQ(fork.offered_paths.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(fork.option(i), e.targets[i]);
    EXPECT_EQ(fork.option_path(i).end(), e.targets[i]);
    EXPECT_EQ(fork.option_path(i).start(), e.start);
  }
  EXPECT_EQ(s.movements[1].mode, TherapyMode::active_assisted);
  EXPECT_EQ(s.movements[1].kind, ExerciseKind::point_to_point);
  EXPECT_TRUE(s.movements[1].starts_where_previous_ended);
  EXPECT_FALSE(s.movements[2].starts_where_previous_ended);
}

TEST(MovementSchedule, InterceptMeetsTheBallInsideTheWorkspace) {
  Exercise e;
  e.kind = ExerciseKind::intercept;
  // Tossed up from below the workspace: it peaks inside it about 0.47 s after the launch.
  e.launch.position = Eigen::Vector3d(0.05, 0.35, -1.0);
  e.launch.velocity = Eigen::Vector3d(0.0, -0.5, 4.65);
  e.duration_s = 2.0;
  const auto s = MovementSchedule::from_plan(Plan{{e}});
  ASSERT_EQ(s.movements.size(), 1u);
  const Movement& m = s.movements[0];
  EXPECT_TRUE(m.has_ball);
  EXPECT_GE(m.intercept_s, 0.3);
  EXPECT_LE(m.intercept_s, 2.0);
  const double t = m.intercept_s;
  const Eigen::Vector3d ball =
      e.launch.position + e.launch.velocity * t + 0.5 * t * t * e.launch.gravity;
  EXPECT_LT((m.path.end() - ball).norm(), 1e-9);
  EXPECT_DOUBLE_EQ(m.path.duration_s(), t);
}

TEST(MovementSchedule, SuperpositionAddsItsPartsAndUpAndOverLifts) {
  Exercise shelf;
  shelf.kind = ExerciseKind::superposition;
  shelf.targets = {Eigen::Vector3d(0.12, 0, 0)};
  shelf.parts = {SuperpositionPart{Eigen::Vector3d(0, 0, 0.1), 0.8, 1.2}};
  Exercise over;
  over.kind = ExerciseKind::up_and_over;
  over.start = Eigen::Vector3d(0.12, 0, 0.1);
  over.targets = {Eigen::Vector3d(0.12, 0.15, 0.1)};
  over.height_m = 0.05;
  over.return_to_start = true;
  const auto s = MovementSchedule::from_plan(Plan{{shelf, over}});
  ASSERT_EQ(s.movements.size(), 3u);
  EXPECT_LT((s.movements[0].path.end() - Eigen::Vector3d(0.12, 0, 0.1)).norm(), 1e-12);
  EXPECT_DOUBLE_EQ(s.movements[0].path.duration_s(), 2.0);
  // The shelf's end is the next exercise's start: no transfer movement.
  const Movement& up = s.movements[1];
  EXPECT_EQ(up.kind, ExerciseKind::up_and_over);
  EXPECT_NEAR(up.path.at(0.5 * up.path.duration_s()).position.z(), 0.15, 1e-9);
  EXPECT_NEAR(s.movements[2].path.at(0.5 * up.path.duration_s()).position.z(), 0.15, 1e-9);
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

namespace bead::engine {
namespace {

// The session's cap (the plan's force_cap_n) limits every exercise's.
TEST(MovementSchedule, ThePlansForceCapLimitsEveryMovement) {
  Plan plan = bead::testing::demo_plan();
  plan.exercises[0].force_cap_n = 60.0;
  plan.force_cap_n = 25.0;
  for (const Movement& m : MovementSchedule::from_plan(plan).movements)
    EXPECT_DOUBLE_EQ(m.force_cap_n, 25.0);
  plan.force_cap_n = 80.0;
  for (const Movement& m : MovementSchedule::from_plan(plan).movements)
    EXPECT_DOUBLE_EQ(m.force_cap_n, 60.0);
}

}  // namespace
}  // namespace bead::engine
