#include "engine/therapy/plan_check.hpp"

#include <gtest/gtest.h>

#include "demo_plan.hpp"

namespace bead::engine {
namespace {

bool mentions(const Error& e, const std::string& phrase) {
  return e.message.find(phrase) != std::string::npos;
}

Error plan_error(const Plan& plan, const RobotConfig& robot = {}) {
  auto checked = check_plan(plan, robot, "plan");
  EXPECT_FALSE(checked.ok());
  return checked.ok() ? Error{} : checked.error();
}

Exercise reach(Eigen::Vector3d target) {
  Exercise e;
  e.targets = {target};
  return e;
}

Exercise fork(std::vector<Eigen::Vector3d> targets) {
  Exercise e;
  e.kind = ExerciseKind::fork;
  e.mode = TherapyMode::active_assisted;
  e.targets = std::move(targets);
  return e;
}

TEST(PlanCheck, ADemoPlanPassesWithItsSchedule) {
  auto schedule = check_plan(bead::testing::demo_plan(), RobotConfig{}, "plan");
  ASSERT_TRUE(schedule.ok()) << schedule.error().message;
  EXPECT_EQ(schedule->movements.size(), 8u);
  EXPECT_DOUBLE_EQ(schedule->duration_s, 16.0);
}

TEST(PlanCheck, StartAtTrialMustBeOneOfThePlansTrials) {
  Plan plan = bead::testing::demo_plan();
  plan.start_at_trial = 7;
  EXPECT_TRUE(check_plan(plan, RobotConfig{}, "plan").ok());
  plan.start_at_trial = 8;
  const Error e = plan_error(plan);
  EXPECT_EQ(e.field, "plan.start_at_trial");
  EXPECT_TRUE(mentions(e, "the plan has 8 trials: start at one of 0 to 7")) << e.message;
}

TEST(PlanCheck, PointsMustLieInsideTheWorkspace) {
  const auto e = plan_error(Plan{{reach({0.1, 0, 0}), reach({0, 0, 0.3})}});
  EXPECT_EQ(e.field, "plan.exercises[1].targets[0]");
  EXPECT_EQ(e.code, "invalid_field");

  Exercise over;
  over.kind = ExerciseKind::up_and_over;
  over.start = {0, 0, 0.25};
  over.targets = {{0.1, 0, 0}};
  EXPECT_EQ(plan_error(Plan{{over}}).field, "plan.exercises[0].from");
}

TEST(PlanCheck, AnUpAndOversApexMustBeInside) {
  Exercise over;
  over.kind = ExerciseKind::up_and_over;
  over.start = {0, 0, 0.1};
  over.targets = {{0.1, 0, 0.1}};
  over.height_m = 0.15;
  const auto e = plan_error(Plan{{over}});
  EXPECT_EQ(e.field, "plan.exercises[0].height_m");
  EXPECT_TRUE(mentions(e, "apex [0.050, 0.000, 0.250]")) << e.message;
}

TEST(PlanCheck, AForksTargetsLieApartAndAwayFromTheStart) {
  const auto close = plan_error(Plan{{fork({{0.1, 0, 0}, {0, 0.1, 0}, {0.1, 0.02, 0}})}});
  EXPECT_EQ(close.field, "plan.exercises[0].targets[2]");
  EXPECT_EQ(close.message,
            "plan.exercises[0].targets[2] is 11.3\u00b0 from targets[0] as seen from start; a fork "
            "needs at least 20\u00b0 between targets or the choice is ambiguous");
  EXPECT_EQ(plan_error(Plan{{fork({{0.1, 0, 0}, {0.01, 0, 0}})}}).field,
            "plan.exercises[0].targets[1]");
  Exercise passive = fork({{0.1, 0, 0}, {0, 0.1, 0}});
  passive.mode = TherapyMode::passive;
  const auto mode = plan_error(Plan{{passive}});
  EXPECT_EQ(mode.field, "plan.exercises[0].mode");
  EXPECT_TRUE(mentions(mode, "the patient chooses")) << mode.message;
}

TEST(PlanCheck, TheInitiatingForceIsBelowEveryCap) {
  Exercise assisted = reach({0.1, 0, 0});
  assisted.mode = TherapyMode::active_assisted;
  assisted.force_threshold_n = 25.0;
  assisted.force_cap_n = 20.0;
  const auto own = plan_error(Plan{{assisted}});
  EXPECT_EQ(own.field, "plan.exercises[0].force_threshold_n");
  EXPECT_TRUE(mentions(own, "above the force cap of 20 N (force_cap_n)")) << own.message;

  assisted.force_cap_n = 100.0;
  Plan capped{{assisted}};
  capped.force_cap_n = 10.0;
  EXPECT_TRUE(mentions(plan_error(capped), "the plan's force_cap_n"));

  RobotConfig weak;
  weak.force_cap_n = 15.0;
  EXPECT_TRUE(mentions(plan_error(Plan{{assisted}}, weak), "the device's cap"));
  assisted.force_threshold_n = 5.0;
  EXPECT_TRUE(check_plan(Plan{{assisted}}, weak, "plan").ok());
}

TEST(PlanCheck, EachModeRunsOnItsTimeMaps) {
  Exercise active = reach({0.1, 0, 0});
  active.mode = TherapyMode::active;
  const auto linear = plan_error(Plan{{active}});
  EXPECT_EQ(linear.field, "plan.exercises[0].time_map.kind");
  EXPECT_TRUE(mentions(linear, "the active bead follows the patient's progress")) << linear.message;
  active.time_map = default_time_map(TherapyMode::active);
  EXPECT_TRUE(check_plan(Plan{{active}}, RobotConfig{}, "plan").ok());

  Exercise steep = reach({0.1, 0, 0});
  steep.time_map.kind = TimeMapKind::quadratic;
  steep.time_map.b_per_s = 5.0;
  EXPECT_EQ(plan_error(Plan{{steep}}).field, "plan.exercises[0].time_map.b_per_s");
}

TEST(PlanCheck, AnAssistedReachNeedsADirectionToPushToward) {
  Exercise assisted = reach({0.06, 0, 0});
  assisted.mode = TherapyMode::active_assisted;
  assisted.start = {0.05, 0, 0};
  EXPECT_EQ(plan_error(Plan{{assisted}}).field, "plan.exercises[0].targets[0]");
}

TEST(PlanCheck, TheBallMustBeReachable) {
  Exercise ball;
  ball.kind = ExerciseKind::intercept;
  ball.launch.position = {-1, 0, 0};
  ball.launch.velocity = {0, 0, 0};
  const auto dropped = plan_error(Plan{{ball}});
  EXPECT_EQ(dropped.field, "plan.exercises[0].launch");
  EXPECT_TRUE(mentions(dropped, "the ball never enters the workspace")) << dropped.message;
  ball.launch.velocity = {11, 0, 0};
  EXPECT_EQ(plan_error(Plan{{ball}}).field, "plan.exercises[0].launch.velocity");
  ball.launch.velocity = {2, 0, 2.5};
  ball.launch.position = {-1, 0, 0.1};
  EXPECT_TRUE(check_plan(Plan{{ball}}, RobotConfig{}, "plan").ok());
}

TEST(PlanCheck, PlannedPathsStayInsideAndPlansStayShort) {
  // Both targets are inside, the straight reach between them passes the column too closely.
  Exercise inner;
  inner.targets = {{0.19, 0.13, 0}, {0.19, -0.13, 0}};
  const auto path = plan_error(Plan{{inner}});
  EXPECT_EQ(path.field, "plan.exercises[0]");
  EXPECT_TRUE(mentions(path, "the path to targets[1] leaves the workspace at t = "))
      << path.message;

  Exercise many = reach({0.1, 0, 0});
  many.targets.push_back({0, 0.1, 0});
  many.return_to_start = true;
  many.repetitions = 100;
  const auto long_plan = plan_error(Plan{std::vector<Exercise>(6, many)});
  EXPECT_EQ(long_plan.field, "plan.exercises");
  EXPECT_TRUE(mentions(long_plan, "more than 2000 movements")) << long_plan.message;

  EXPECT_EQ(plan_error(Plan{}).field, "plan.exercises");
}

}  // namespace
}  // namespace bead::engine
