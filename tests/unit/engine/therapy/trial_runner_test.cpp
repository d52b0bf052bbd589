#include "engine/therapy/trial_runner.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "allocation_counter.hpp"
#include "mixed_session.hpp"
#include "session_recording.hpp"

// The therapy modes and exercise kinds, run through whole sessions with simulated patients.
namespace bead::engine {
namespace {

using bead::testing::fork_exercise;
using bead::testing::intercept_exercise;
using bead::testing::mixed_plan;
using bead::testing::patient;
using bead::testing::Recording;
using bead::testing::run_session;
using bead::testing::trembling_patient;

constexpr std::uint64_t kManyTicks = 2'000'000;

Recording run(const Plan& plan, const PatientModel& model, std::uint64_t max_ticks = kManyTicks) {
  Session s(SessionConfig{}, MovementSchedule::from_plan(plan), model);
  Recording r = run_session(
      s, [](Session&, std::uint64_t) {}, max_ticks);
  EXPECT_TRUE(s.finished());
  return r;
}

std::vector<TrialRecord> outbound(const Recording& r) {
  std::vector<TrialRecord> out;
  for (const TrialRecord& t : r.trials)
    if (!t.is_return) out.push_back(t);
  return out;
}

// Amirabdollahian eqs 19-22: the measured force picks the target the patient pushes toward.
TEST(TherapyModes, ForkSelectsTheIntendedTargetOfPatientsOfStrengthPointThreeAndAbove) {
  int trials = 0, agree = 0;
  for (const double strength : {0.3, 0.5, 0.75, 1.0}) {
    PatientModel p = patient(strength, 11 + static_cast<std::uint64_t>(strength * 100));
    p.intent.random = true;
    p.tremor.amplitude_n = 0.5;
    const Recording r = run(Plan{{fork_exercise(TherapyMode::active_assisted, 50)}}, p);
    for (const TrialRecord& t : outbound(r)) {
      ++trials;
      EXPECT_EQ(t.kind, ExerciseKind::fork);
      EXPECT_GE(t.intended_target, 0);
      EXPECT_FALSE(t.robot_initiated) << "strength " << strength << " trial " << t.index;
      if (t.selected_target == t.intended_target) ++agree;
      EXPECT_EQ(t.outcome, TrialOutcome::reached) << "strength " << strength << " " << t.index;
    }
  }
  EXPECT_EQ(trials, 200);
  EXPECT_GE(agree, 198) << "selected == intended in " << agree << " of " << trials;
}

TEST(TherapyModes, ForkWithALimpPatientSelectsNothingBeforeTheTimeout) {
  const Exercise e = fork_exercise(TherapyMode::active_assisted, 3);
  const Recording r = run(Plan{{e}}, patient(0.0, 5));
  const auto trials = outbound(r);
  ASSERT_EQ(trials.size(), 3u);
  for (const TrialRecord& t : trials) {
    EXPECT_TRUE(t.robot_initiated);
    EXPECT_NEAR(t.initiation_s, e.initiation_timeout_s, 0.002);
    EXPECT_EQ(t.selected_target, 0);  // the robot takes the first offered target
    EXPECT_EQ(t.outcome, TrialOutcome::reached);
  }
}

TEST(TherapyModes, ActiveAssistedWaitsForTheForceTowardTheTargetThenAssists) {
  Exercise e;
  e.mode = TherapyMode::active_assisted;
  e.targets = {Eigen::Vector3d(0.12, 0.0, 0.0)};
  e.duration_s = 1.5;
  PatientModel weak = patient(0.3, 3);
  weak.reaction_time_s = 0.6;
  const Recording r = run(Plan{{e}}, weak);
  ASSERT_EQ(r.trials.size(), 1u);
  const TrialRecord& t = r.trials[0];
  EXPECT_FALSE(t.robot_initiated);
  // Initiated after the patient's reaction time, by its own push.
  EXPECT_GT(t.initiation_s, 0.6);
  EXPECT_LT(t.initiation_s, 1.2);
  EXPECT_EQ(t.outcome, TrialOutcome::reached);
  EXPECT_GT(t.assist_impulse_ns, 0.0);
  // Until then the robot held the hand at the start.
  for (const Sample& s : r.samples) {
    if (s.t_s > e.rest_s + 0.55) break;
    EXPECT_LT((s.hand_position - e.start).norm(), 0.002) << s.t_s;
  }
}

// Active: transparent inside the corridor, a spring back to the path outside it.
TEST(TherapyModes, ActiveLeavesTheHandFreeInsideTheCorridorAndPullsItBackOutside) {
  Exercise e;
  e.mode = TherapyMode::active;
  e.time_map.kind = TimeMapKind::progress;
  e.targets = {Eigen::Vector3d(0.15, 0.0, 0.0)};
  e.corridor_m = 0.01;
  const Recording strong = run(Plan{{e}}, patient(1.0, 9));
  ASSERT_EQ(strong.trials.size(), 1u);
  EXPECT_EQ(strong.trials[0].outcome, TrialOutcome::reached);
  EXPECT_EQ(strong.trials[0].assist_impulse_ns, 0.0) << "a strong patient needs no assistance";
  EXPECT_EQ(strong.trials[0].stalls, 0);

  // A limp arm shaken across the path by a slow, strong tremor leaves the corridor: the
  // robot's force then points back toward the path.
  Exercise off = e;
  off.movement_timeout_s = 4.0;
  PatientModel tremor = patient(0.0, 4);
  tremor.tremor.amplitude_n = 12.0;
  tremor.tremor.frequency_hz = 1.0;
  const Recording r = run(Plan{{off}}, tremor);
  int inside = 0, outside = 0;
  for (std::size_t i = 1; i < r.samples.size(); ++i) {
    // A tick's force comes from the hand as the tick began: the previous sample's.
    const Sample& sample = r.samples[i];
    if (sample.trial_index != 0 || sample.state != SessionState::running) continue;
    const Eigen::Vector3d d = r.samples[i - 1].hand_position - sample.bead_position;
    const Eigen::Vector3d f = sample.command_force;
    if (d.norm() <= off.corridor_m) {
      ++inside;
      EXPECT_EQ(f.norm(), 0.0) << sample.t_s;
    } else if (f.norm() > 0.0) {
      ++outside;
      EXPECT_LT(f.dot(d), 0.0) << "the pull points back to the path, t = " << sample.t_s;
    }
  }
  EXPECT_GT(inside, 100);
  EXPECT_GT(outside, 100);
}

TEST(TherapyModes, ActiveRecordsAStallAndTimesOutWithALimpPatient) {
  Exercise e;
  e.mode = TherapyMode::active;
  e.time_map.kind = TimeMapKind::progress;
  e.targets = {Eigen::Vector3d(0.1, 0.0, 0.0)};
  e.stall_s = 2.0;
  e.movement_timeout_s = 5.0;
  const Recording r = run(Plan{{e}}, patient(0.0, 1));
  ASSERT_EQ(r.trials.size(), 1u);
  EXPECT_EQ(r.trials[0].outcome, TrialOutcome::timed_out);
  EXPECT_EQ(r.trials[0].stalls, 1);
  int stalls = 0;
  for (const SessionEvent& ev : r.events) {
    if (ev.kind != SessionEventKind::stall) continue;
    ++stalls;
    EXPECT_NEAR(ev.value, 2.0, 0.002);
    EXPECT_NEAR(ev.t_s, e.rest_s + 2.0, 0.01);
  }
  EXPECT_EQ(stalls, 1);
}

// Passive, and assisted (the robot keeps the path's shape; a weak patient initiates).
TEST(TherapyModes, UpAndOverClearsTheObstacle) {
  for (const TherapyMode mode : {TherapyMode::passive, TherapyMode::active_assisted}) {
    Exercise e;
    e.kind = ExerciseKind::up_and_over;
    e.mode = mode;
    e.start = Eigen::Vector3d(0.0, -0.1, -0.05);
    e.targets = {Eigen::Vector3d(0.0, 0.1, -0.05)};
    e.height_m = 0.12;
    e.duration_s = 2.0;
    const Recording r = run(Plan{{e}}, patient(mode == TherapyMode::passive ? 0.0 : 0.3, 2));
    ASSERT_EQ(r.trials.size(), 1u);
    EXPECT_EQ(r.trials[0].outcome, TrialOutcome::reached) << to_string(mode);
    EXPECT_FALSE(r.trials[0].robot_initiated) << to_string(mode);
    // Where the hand crosses the obstacle's line (y = 0) it is above the obstacle's top. An
    // assisted robot starts its path when it detects the patient's push, some 0.3 s after the
    // patient began: the patient, ahead on the path, pulls the hand down by a few mm more.
    double crossing_z = -1.0;
    for (std::size_t i = 1; i < r.samples.size(); ++i) {
      if (r.samples[i - 1].hand_position.y() < 0.0 && r.samples[i].hand_position.y() >= 0.0)
        crossing_z = r.samples[i].hand_position.z();
    }
    const double margin = mode == TherapyMode::passive ? 0.005 : 0.01;
    EXPECT_GT(crossing_z, -0.05 + e.height_m - margin) << to_string(mode);
  }
}

TEST(TherapyModes, TargetSwitchingReachesTheNewTarget) {
  Exercise e;
  e.kind = ExerciseKind::superposition;
  e.targets = {Eigen::Vector3d(0.12, 0.05, 0.0)};
  // Flash-Henis: at 0.6 s the target jumps; the path adds the displacement to the new one.
  const Eigen::Vector3d new_target(0.12, -0.08, 0.0);
  e.parts = {SuperpositionPart{new_target - e.targets[0], 0.6, e.duration_s}};
  const Recording r = run(Plan{{e}}, patient(0.0, 2));
  ASSERT_EQ(r.trials.size(), 1u);
  EXPECT_LT((r.trials[0].target - new_target).norm(), 1e-12);
  EXPECT_LT(r.trials[0].endpoint_error_m, 0.005);
  EXPECT_EQ(r.trials[0].outcome, TrialOutcome::reached);
}

TEST(TherapyModes, AHealthyPatientCatchesAReachableBall) {
  PatientModel healthy = patient(1.0, 8);
  healthy.reaction_time_s = 0.15;
  const Recording r = run(Plan{{intercept_exercise(TherapyMode::active)}}, healthy);
  ASSERT_EQ(r.trials.size(), 1u);
  EXPECT_EQ(r.trials[0].outcome, TrialOutcome::caught);
  EXPECT_EQ(r.trials[0].kind, ExerciseKind::intercept);
  // Without a patient's effort, the robot in active mode does not catch it.
  const Recording limp = run(Plan{{intercept_exercise(TherapyMode::active)}}, patient(0.0, 8));
  ASSERT_EQ(limp.trials.size(), 1u);
  EXPECT_EQ(limp.trials[0].outcome, TrialOutcome::missed);
  // In passive mode the robot takes the limp arm to the ball.
  const Recording passive = run(Plan{{intercept_exercise(TherapyMode::passive)}}, patient(0.0, 8));
  ASSERT_EQ(passive.trials.size(), 1u);
  EXPECT_EQ(passive.trials[0].outcome, TrialOutcome::caught);
}

// E-stop in every mode: the next tick commands zero force and the session is aborted.
TEST(TherapyModes, EstopStopsWithinOneTickInEveryMode) {
  for (const TherapyMode mode :
       {TherapyMode::passive, TherapyMode::active_assisted, TherapyMode::active}) {
    Exercise e;
    e.mode = mode;
    if (mode == TherapyMode::active) e.time_map.kind = TimeMapKind::progress;
    e.targets = {Eigen::Vector3d(0.12, 0.0, 0.0)};
    PatientModel p = patient(0.5, 3);
    p.weight_support = 0.6;  // the robot must work against the arm's weight
    Session s(SessionConfig{}, MovementSchedule::from_plan(Plan{{e}}), p);
    const std::uint64_t estop_tick = 1400;
    const Recording r = run_session(s, [&](Session& session, std::uint64_t tick) {
      if (tick == estop_tick) {
        EXPECT_TRUE(session.request(SessionCommand::estop).ok());
      }
    });
    ASSERT_GT(r.samples.size(), estop_tick) << to_string(mode);
    EXPECT_EQ(r.samples[estop_tick - 1].state, SessionState::running) << to_string(mode);
    for (std::size_t i = estop_tick; i < r.samples.size(); ++i) {
      ASSERT_EQ(r.samples[i].state, SessionState::aborted) << to_string(mode) << " " << i;
      ASSERT_EQ(r.samples[i].command_force.norm(), 0.0) << to_string(mode) << " " << i;
    }
    ASSERT_EQ(r.trials.size(), 1u) << to_string(mode);
    EXPECT_EQ(r.trials[0].outcome, TrialOutcome::aborted) << to_string(mode);
  }
}

TEST(TherapyModes, PauseInActiveModeHoldsTheHandAndResumesWithoutAJump) {
  Exercise e;
  e.mode = TherapyMode::active;
  e.time_map.kind = TimeMapKind::progress;
  e.targets = {Eigen::Vector3d(0.15, 0.0, 0.0)};
  PatientModel p = patient(0.4, 6);
  Session s(SessionConfig{}, MovementSchedule::from_plan(Plan{{e}}), p);
  const Recording r = run_session(s, [](Session& session, std::uint64_t tick) {
    if (tick == 1300) {
      EXPECT_TRUE(session.request(SessionCommand::pause).ok());
    }
    if (tick == 3300) {
      EXPECT_TRUE(session.request(SessionCommand::resume).ok());
    }
  });
  ASSERT_GT(r.samples.size(), 3300u);
  // Held: the hand hardly moves between the end of the ramp and the resume.
  EXPECT_LT((r.samples[3299].hand_position - r.samples[1700].hand_position).norm(), 0.01);
  double max_bead_step = 0.0;
  for (std::size_t i = 1; i < r.samples.size(); ++i) {
    if (r.samples[i].trial_index != 0 || r.samples[i - 1].trial_index != 0) continue;
    max_bead_step = std::max(max_bead_step,
                             (r.samples[i].bead_position - r.samples[i - 1].bead_position).norm());
  }
  EXPECT_LT(max_bead_step, 0.005);
  ASSERT_EQ(r.trials.size(), 1u);
  EXPECT_EQ(r.trials[0].outcome, TrialOutcome::reached);
}

}  // namespace
}  // namespace bead::engine

namespace bead::engine {
namespace {

// Box2D-style golden test: a change that alters any sample of this run changes the hash. When a
// change is meant to alter the simulation, update the constant and say so in the commit.
TEST(TherapyModes, GoldenHashOfAMixedSession) {
  const Recording r = run(mixed_plan(), trembling_patient());
  EXPECT_EQ(r.samples.size(), 23344u);
  EXPECT_EQ(bead::testing::sample_hash(r.samples), 637195827613630955u);
  int outcomes[5] = {};
  for (const TrialRecord& t : r.trials) ++outcomes[static_cast<int>(t.outcome)];
  // Everything reached but the ball (this patient, assisted, catches it too).
  EXPECT_EQ(outcomes[static_cast<int>(TrialOutcome::reached)],
            static_cast<int>(r.trials.size()) - 1)
      << "timed out " << outcomes[1] << ", missed " << outcomes[3];
  EXPECT_EQ(outcomes[static_cast<int>(TrialOutcome::caught)], 1);
}

TEST(TherapyModes, TicksOfEveryModeAllocateNothing) {
  Session s(SessionConfig{}, MovementSchedule::from_plan(mixed_plan()), trembling_patient());
  s.attach();
  ASSERT_TRUE(s.request(SessionCommand::start).ok());
  long allocations = 0;
  Recording sink;
  for (std::uint64_t tick = 0; !s.finished() && tick < kManyTicks; ++tick) {
    if (tick == 5000) {
      EXPECT_TRUE(s.request(SessionCommand::pause).ok());
    }
    if (tick == 6000) {
      EXPECT_TRUE(s.request(SessionCommand::resume).ok());
    }
    {
      const bead::testing::ScopedAllocationCount counted;
      s.tick();
      allocations += counted.count();
    }
    bead::testing::drain(s, sink);
    sink.samples.clear();
  }
  EXPECT_TRUE(s.finished());
  EXPECT_EQ(allocations, 0);
  EXPECT_GT(sink.trials.size(), 10u);
}

}  // namespace
}  // namespace bead::engine

namespace bead::engine {
namespace {

double max_bead_step_m(const Recording& r) {
  double step = 0.0;
  for (std::size_t i = 1; i < r.samples.size(); ++i) {
    if (r.samples[i].state != SessionState::running) continue;
    step = std::max(step, (r.samples[i].bead_position - r.samples[i - 1].bead_position).norm());
  }
  return step;
}

// A movement that ends off its planned end (an active timeout) is followed by one that starts
// where the bead is: the bead never jumps, whatever the modes.
TEST(TherapyModes, TheBeadNeverJumpsBetweenMovementsOfDifferentModes) {
  Exercise active;
  active.mode = TherapyMode::active;
  active.time_map.kind = TimeMapKind::progress;
  active.targets = {Eigen::Vector3d(0.12, 0.0, 0.0)};
  active.movement_timeout_s = 2.0;
  Exercise passive;
  passive.start = Eigen::Vector3d(0.12, 0.0, 0.0);
  passive.targets = {Eigen::Vector3d(0.0, 0.1, 0.0)};
  const Recording r = run(Plan{{active, passive}}, patient(0.0, 3));
  ASSERT_EQ(r.trials.size(), 2u);
  EXPECT_EQ(r.trials[0].outcome, TrialOutcome::timed_out);
  EXPECT_EQ(r.trials[1].outcome, TrialOutcome::reached);
  // At 1 kHz a 0.12 m reach in 2 s moves the bead at most ~0.12 mm per tick.
  EXPECT_LT(max_bead_step_m(r), 0.0003);
  // The passive reach started from where the limp hand was left, not from the planned start.
  EXPECT_GT((r.trials[1].from - passive.start).norm(), 0.05);
}

TEST(TherapyModes, AnActiveForkWithoutAChoiceRecordsNone) {
  Exercise e = fork_exercise(TherapyMode::active, 1);
  e.time_map.kind = TimeMapKind::progress;
  e.movement_timeout_s = 2.0;
  e.return_to_start = false;
  const Recording r = run(Plan{{e}}, patient(0.0, 3));
  ASSERT_EQ(r.trials.size(), 1u);
  EXPECT_EQ(r.trials[0].outcome, TrialOutcome::timed_out);
  EXPECT_EQ(r.trials[0].selected_target, -1);
}

// Paused, an active movement is held, even with no assistance, and nothing ends.
TEST(TherapyModes, APausedActiveMovementIsHeldAndDoesNotEnd) {
  Exercise e;
  e.mode = TherapyMode::active;
  e.time_map.kind = TimeMapKind::progress;
  e.targets = {Eigen::Vector3d(0.12, 0.0, 0.0)};
  e.assistance = 0.0;
  // The simulated patient pushes on through the pause (10 N at most): the hold yields ~1 cm.
  Session s(SessionConfig{}, MovementSchedule::from_plan(Plan{{e}}), patient(0.25, 4));
  const Recording r = run_session(s, [](Session& session, std::uint64_t tick) {
    if (tick == 900) {
      EXPECT_TRUE(session.request(SessionCommand::pause).ok());
    }
    if (tick == 4900) {
      EXPECT_TRUE(session.request(SessionCommand::resume).ok());
    }
  });
  ASSERT_GT(r.samples.size(), 4900u);
  EXPECT_TRUE(r.trials.empty() || r.trials[0].end_s > 4.9);
  EXPECT_LT((r.samples[4899].hand_position - r.samples[1300].hand_position).norm(), 0.015);
  EXPECT_EQ(r.samples[4899].state, SessionState::paused);
  ASSERT_EQ(r.trials.size(), 1u);
  EXPECT_EQ(r.trials[0].outcome, TrialOutcome::reached);
}

// The move into an up-and-over exercise is a straight passive reach: the obstacle is the
// exercise's, not the transfer's.
TEST(MovementSchedule, TheMoveIntoAnExerciseIsStraightWithDefaultGuidance) {
  Exercise reach;
  reach.targets = {Eigen::Vector3d(0.1, -0.05, 0.0)};
  Exercise over;
  over.kind = ExerciseKind::up_and_over;
  over.mode = TherapyMode::active_assisted;
  over.assistance = 0.0;
  over.targets = {Eigen::Vector3d(0.0, 0.12, 0.0)};
  over.height_m = 0.1;
  const auto s = MovementSchedule::from_plan(Plan{{reach, over}});
  ASSERT_EQ(s.movements.size(), 3u);
  const Movement& move = s.movements[1];
  EXPECT_TRUE(move.is_return);
  EXPECT_EQ(move.kind, ExerciseKind::point_to_point);
  EXPECT_EQ(move.mode, TherapyMode::passive);
  EXPECT_DOUBLE_EQ(move.assistance, 1.0);
  EXPECT_FALSE(move.keeps_shape);
  EXPECT_NEAR(move.path.at(0.5 * move.path.duration_s()).position.z(), 0.0, 1e-12);
  EXPECT_TRUE(s.movements[2].keeps_shape);
}

}  // namespace
}  // namespace bead::engine
