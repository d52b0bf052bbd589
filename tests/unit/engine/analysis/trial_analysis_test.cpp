#include "engine/analysis/trial_analysis.hpp"

#include <gtest/gtest.h>

namespace bead::engine {
namespace {

// Samples of a reach along x at constant speed with the given forces, for trial `index`.
void add_trial(TrialAnalyzer& analyzer, std::int32_t index, double t0,
               const Eigen::Vector3d& command, const Eigen::Vector3d& interaction) {
  const Trajectory reach = Trajectory::min_jerk(Eigen::Vector3d::Zero(), {0.1, 0, 0}, 1.0);
  for (int k = 0; k <= 1200; ++k) {
    Sample s;
    s.t_s = t0 + k * 0.001;
    const TrajectoryPoint p = reach.at(k * 0.001 - 0.1);
    s.hand_position = p.position;
    s.hand_velocity = p.velocity;
    s.command_force = command;
    s.interaction_force = interaction;
    s.trial_index = index;
    analyzer.add(s);
  }
}

TEST(TrialAnalysis, TrialsAnalysedAfterLaterSamplesArrivedAndForkChoices) {
  Exercise fork;
  fork.kind = ExerciseKind::fork;
  fork.mode = TherapyMode::active_assisted;
  fork.targets = {Eigen::Vector3d(0.1, 0, 0), Eigen::Vector3d(0, 0.1, 0)};
  fork.return_to_start = true;
  const MovementSchedule schedule = MovementSchedule::from_plan(Plan{{fork}});
  TrialAnalyzer analyzer(schedule);
  // Both trials' samples arrive before either record (a fast session runs ahead).
  add_trial(analyzer, 0, 0.5, Eigen::Vector3d(2, 0, 0), Eigen::Vector3d(-1, 0, 0));
  add_trial(analyzer, 1, 2.5, Eigen::Vector3d::Zero(), Eigen::Vector3d(3, 0, 0));
  TrialRecord first;
  first.index = 0;
  first.start_s = 0.5;
  first.target = Eigen::Vector3d(0.1, 0, 0);
  first.selected_target = 0;
  first.intended_target = 1;
  first.initiation_s = 0.42;
  const TrialMetrics a = analyzer.analyze(first);
  ASSERT_TRUE(a.movement.ok()) << a.movement.error().message;
  EXPECT_EQ(a.movement->speed_peaks, 1);
  EXPECT_NEAR(*a.movement->reaction_time_s, a.movement->onset_s - 0.5, 1e-12);
  EXPECT_LT(*a.movement->endpoint_error_m, 1e-6);
  EXPECT_LT(*a.movement->max_deviation_m, 1e-6);  // on the planned path to targets[0]
  // W = F . displacement: the robot 2 N over 0.1 m, the patient against it.
  EXPECT_NEAR(a.robot_work_j, 0.2, 2e-3);
  EXPECT_NEAR(a.patient_work_j, -0.1, 1e-3);
  EXPECT_DOUBLE_EQ(a.assistance_ratio, 1.0);
  ASSERT_TRUE(a.choice_correct.has_value());
  EXPECT_FALSE(*a.choice_correct);
  EXPECT_DOUBLE_EQ(*a.decision_time_s, 0.42);

  TrialRecord second;
  second.index = 1;
  second.start_s = 2.5;
  second.target = Eigen::Vector3d::Zero();
  const TrialMetrics b = analyzer.analyze(second);
  ASSERT_TRUE(b.movement.ok()) << b.movement.error().message;
  EXPECT_NEAR(b.patient_work_j, 0.3, 3e-3);
  EXPECT_DOUBLE_EQ(b.assistance_ratio, 0.0);
  EXPECT_FALSE(b.choice_correct.has_value());  // a return offers one target
  // Nothing is left for a trial with no samples.
  TrialRecord none;
  none.index = 2;
  EXPECT_EQ(analyzer.analyze(none).movement.error().code, "no_samples");
}

}  // namespace
}  // namespace bead::engine

namespace bead::engine {
namespace {

TEST(TrialAnalysis, APauseKeepsTheTimeBaseAndAGapIsReported) {
  const MovementSchedule schedule = MovementSchedule::from_plan(Plan{{Exercise{}}});
  TrialAnalyzer analyzer(schedule);
  add_trial(analyzer, 0, 0.0, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  // Two seconds held still, paused, at the end of the reach: the samples stay 1 ms apart.
  Sample held;
  held.hand_position = Eigen::Vector3d(0.1, 0, 0);
  held.trial_index = 0;
  held.state = SessionState::paused;
  for (int k = 1; k <= 2000; ++k) {
    held.t_s = 1.2 + k * 0.001;
    analyzer.add(held);
  }
  TrialRecord t;
  t.index = 0;
  t.target = Eigen::Vector3d(0.1, 0, 0);
  t.robot_initiated = true;
  const TrialMetrics m = analyzer.analyze(t);
  ASSERT_TRUE(m.movement.ok()) << m.movement.error().message;
  EXPECT_NEAR(m.movement->peak_speed_m_per_s, 1.875 * 0.1, 1e-4);  // not diluted by the pause
  EXPECT_NEAR(m.movement->movement_time_s, 0.881, 0.002);
  EXPECT_FALSE(m.choice_correct.has_value());

  // Lost samples (a gap in the telemetry) are reported, not analysed on a wrong clock.
  add_trial(analyzer, 1, 5.0, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  Sample late = held;
  late.trial_index = 1;
  late.state = SessionState::running;
  late.t_s = 7.0;
  analyzer.add(late);
  t.index = 1;
  EXPECT_EQ(analyzer.analyze(t).movement.error().code, "telemetry_gap");
}

}  // namespace
}  // namespace bead::engine

namespace bead::engine {
namespace {

// A caught ball: a predictive sub-movement, then a corrective one that starts before the first
// has stopped, the catch at the trial's last sample.
TEST(TrialAnalysis, ACaughtBallHasItsInterceptionPointAfterTheDistinctPmv) {
  const MovementSchedule schedule = MovementSchedule::from_plan(Plan{{Exercise{}}});
  TrialAnalyzer analyzer(schedule);
  const Trajectory predictive = Trajectory::min_jerk(Eigen::Vector3d::Zero(), {0.1, 0, 0}, 0.6);
  const Trajectory corrective = Trajectory::min_jerk(Eigen::Vector3d::Zero(), {0, 0.04, 0}, 0.4);
  constexpr double kCorrectiveAtS = 0.5;
  constexpr int kSamples = 800;  // caught at 0.8 s, before the corrective one ends
  for (int k = 0; k <= kSamples; ++k) {
    const double t = k * 0.001;
    Sample s;
    s.t_s = 1.0 + t;
    s.hand_position = predictive.at(t).position;
    if (t > kCorrectiveAtS) s.hand_position += corrective.at(t - kCorrectiveAtS).position;
    s.trial_index = 0;
    analyzer.add(s);
  }
  TrialRecord trial;
  trial.index = 0;
  trial.start_s = 1.0;
  trial.kind = ExerciseKind::intercept;
  trial.outcome = TrialOutcome::caught;
  const TrialMetrics m = analyzer.analyze(trial);
  ASSERT_TRUE(m.movement.ok()) << m.movement.error().message;
  ASSERT_TRUE(m.movement->pmv.distinct);
  ASSERT_TRUE(m.interception.has_value());
  EXPECT_DOUBLE_EQ(m.interception->time_s, 1.0 + kSamples * 0.001);
  ASSERT_TRUE(m.interception->pmv_to_ip_s && m.interception->pmv_to_ip_m);
  EXPECT_NEAR(*m.interception->pmv_to_ip_s, m.interception->time_s - m.movement->pmv.time_s, 1e-12);
  EXPECT_GT(*m.interception->pmv_to_ip_s, 0.05);
  EXPECT_NEAR(*m.interception->pmv_to_ip_m,
              (m.interception->position - m.movement->pmv.position).norm(), 1e-12);

  // Missed, or not an intercept: no interception.
  add_trial(analyzer, 1, 3.0, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  TrialRecord missed = trial;
  missed.index = 1;
  missed.outcome = TrialOutcome::missed;
  EXPECT_FALSE(analyzer.analyze(missed).interception.has_value());
}

}  // namespace
}  // namespace bead::engine
