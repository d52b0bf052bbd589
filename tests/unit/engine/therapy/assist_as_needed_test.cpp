#include "engine/therapy/assist_as_needed.hpp"

#include <gtest/gtest.h>

#include "engine/therapy/sample.hpp"

namespace bead::engine {
namespace {

TrialRecord good_reach() {
  TrialRecord t;
  t.outcome = TrialOutcome::reached;
  t.start_s = 10.0;
  t.initiation_s = 0.5;
  t.end_s = 12.5;  // two seconds of movement
  t.planned_duration_s = 2.0;
  t.endpoint_error_m = 0.005;
  return t;
}

TEST(AssistAsNeeded, ARunOfGoodReachesLowersTheAssistanceByAStep) {
  AssistAsNeeded rule;
  rule.enabled = true;
  AssistanceState s{0.8, 0, AssistanceChange::none};
  s = next_assistance(rule, s, good_reach());
  s = next_assistance(rule, s, good_reach());
  EXPECT_DOUBLE_EQ(s.assistance, 0.8);
  EXPECT_EQ(s.successes, 2);
  s = next_assistance(rule, s, good_reach());
  EXPECT_DOUBLE_EQ(s.assistance, 0.7);
  EXPECT_EQ(s.change, AssistanceChange::lowered);
  EXPECT_EQ(s.successes, 0) << "the run starts again after a change";
}

TEST(AssistAsNeeded, AFailedReachRaisesItAndTheBoundsHold) {
  AssistAsNeeded rule;
  rule.enabled = true;
  rule.min_assistance = 0.5;
  rule.max_assistance = 0.9;
  TrialRecord failed = good_reach();
  failed.outcome = TrialOutcome::timed_out;
  AssistanceState s = next_assistance(rule, {0.85, 2, AssistanceChange::none}, failed);
  EXPECT_DOUBLE_EQ(s.assistance, 0.9) << "not above max_assistance";
  EXPECT_EQ(s.change, AssistanceChange::raised);
  EXPECT_EQ(s.successes, 0);
  s = next_assistance(rule, s, failed);
  EXPECT_DOUBLE_EQ(s.assistance, 0.9);
  EXPECT_EQ(s.change, AssistanceChange::none) << "at the bound nothing changes";
  rule.successes_to_lower = 1;
  s = next_assistance(rule, {0.52, 0, AssistanceChange::none}, good_reach());
  EXPECT_DOUBLE_EQ(s.assistance, 0.5) << "not below min_assistance";
}

TEST(AssistAsNeeded, TheCriterionJudgesTheRobotsStartTheTimeAndTheAccuracy) {
  AssistAsNeeded rule;
  EXPECT_EQ(judge_trial(rule, good_reach()), TrialVerdict::success);
  TrialRecord t = good_reach();
  t.robot_initiated = true;
  EXPECT_EQ(judge_trial(rule, t), TrialVerdict::failure) << "the robot had to start it";
  t = good_reach();
  t.end_s = t.start_s + t.initiation_s + 3.5;  // 1.75 x the planned 2 s
  EXPECT_EQ(judge_trial(rule, t), TrialVerdict::neither) << "reached, but slowly";
  t = good_reach();
  t.endpoint_error_m = 0.03;
  EXPECT_EQ(judge_trial(rule, t), TrialVerdict::neither) << "reached, but not accurately";
  t.outcome = TrialOutcome::missed;
  EXPECT_EQ(judge_trial(rule, t), TrialVerdict::failure);
  t.outcome = TrialOutcome::aborted;
  EXPECT_EQ(judge_trial(rule, t), TrialVerdict::neither);
  // A slow or inaccurate reach breaks the run.
  rule.enabled = true;
  AssistanceState s = next_assistance(rule, {0.8, 2, AssistanceChange::none}, t);
  EXPECT_EQ(s.successes, 0);
  EXPECT_DOUBLE_EQ(s.assistance, 0.8);
}

TEST(AssistAsNeeded, ChangesHaveNames) {
  for (auto c : {AssistanceChange::none, AssistanceChange::lowered, AssistanceChange::raised,
                 AssistanceChange::therapist}) {
    AssistanceChange back = AssistanceChange::none;
    ASSERT_TRUE(assistance_change_from_string(to_string(c), back));
    EXPECT_EQ(back, c);
  }
  AssistanceChange unknown = AssistanceChange::raised;
  EXPECT_FALSE(assistance_change_from_string("more", unknown));
}

}  // namespace
}  // namespace bead::engine
