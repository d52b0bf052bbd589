#include <gtest/gtest.h>

#include <cstdint>
#include <memory>
#include <utility>

#include "allocation_counter.hpp"
#include "engine/therapy/sample_replay.hpp"
#include "engine/therapy/session.hpp"
#include "mixed_session.hpp"
#include "session_recording.hpp"

namespace bead::engine {
namespace {

using bead::testing::Recording;
using bead::testing::run_session;

void no_commands(Session&, std::uint64_t) {}

// The mixed session (every kind and mode, a patient that trembles and chooses at random) on the
// simulated HapticMaster.
Recording record_mixed_session() {
  Session simulated(SessionConfig{}, MovementSchedule::from_plan(bead::testing::mixed_plan()),
                    bead::testing::trembling_patient());
  Recording recorded = run_session(simulated, no_commands);
  EXPECT_EQ(simulated.state(), SessionState::completed);
  return recorded;
}

// The same plan's session on a replay of `recorded`, without the simulated patient.
std::unique_ptr<Session> replay_session(const Recording& recorded) {
  MovementSchedule schedule = MovementSchedule::from_plan(bead::testing::mixed_plan());
  const Eigen::Vector3d home = schedule.home;
  return std::make_unique<Session>(SessionConfig{}, std::move(schedule),
                                   replay_of(recorded.samples, home));
}

// The tick sees the robot only through HapticDevice: the mixed session recorded on the simulated
// HapticMaster and played back on a ReplayDevice gives the same samples and trials.
TEST(SessionOnAReplay, ReplaysTheMixedSessionSampleForSampleAndTrialForTrial) {
  const Recording recorded = record_mixed_session();
  const std::unique_ptr<Session> replayed = replay_session(recorded);
  const Recording replay = run_session(*replayed, no_commands);
  EXPECT_EQ(replayed->state(), SessionState::completed);

  ASSERT_EQ(replay.samples.size(), recorded.samples.size());
  for (std::size_t i = 0; i < replay.samples.size(); ++i) {
    const Sample& a = recorded.samples[i];
    const Sample& b = replay.samples[i];
    ASSERT_EQ(b.t_s, a.t_s) << i;
    ASSERT_EQ(b.hand_position, a.hand_position) << i;
    ASSERT_EQ(b.hand_velocity, a.hand_velocity) << i;
    ASSERT_EQ(b.interaction_force, a.interaction_force) << i;
    ASSERT_EQ(b.bead_position, a.bead_position) << i;
    ASSERT_EQ(b.command_force, a.command_force) << i;
    ASSERT_EQ(b.trial_index, a.trial_index) << i;
    ASSERT_EQ(b.state, a.state) << i;
    ASSERT_EQ(b.safety_flags, a.safety_flags) << i;
  }

  ASSERT_EQ(replay.trials.size(), recorded.trials.size());
  int forks = 0;
  for (std::size_t i = 0; i < replay.trials.size(); ++i) {
    const TrialRecord& a = recorded.trials[i];
    const TrialRecord& b = replay.trials[i];
    EXPECT_EQ(b.index, a.index);
    EXPECT_EQ(b.outcome, a.outcome) << a.index;
    EXPECT_EQ(b.selected_target, a.selected_target) << a.index;
    EXPECT_EQ(b.start_s, a.start_s) << a.index;
    EXPECT_EQ(b.end_s, a.end_s) << a.index;
    EXPECT_EQ(b.endpoint_error_m, a.endpoint_error_m) << a.index;
    EXPECT_EQ(b.robot_initiated, a.robot_initiated) << a.index;
    if (a.kind == ExerciseKind::fork && !a.is_return) {
      ++forks;
      // The simulated patient's intent is the simulation's: the replay has no patient to ask.
      EXPECT_GE(a.intended_target, 0) << a.index;
      EXPECT_EQ(b.intended_target, -1) << a.index;
    } else {
      EXPECT_EQ(b.intended_target, a.intended_target) << a.index;
    }
  }
  EXPECT_EQ(forks, 3);
}

TEST(SessionOnAReplay, TicksAllocateNothing) {
  const Recording recorded = record_mixed_session();
  const std::unique_ptr<Session> replayed = replay_session(recorded);
  replayed->attach();
  ASSERT_TRUE(replayed->request(SessionCommand::start).ok());
  long allocations = 0;
  Recording sink;
  sink.samples.reserve(recorded.samples.size());
  sink.trials.reserve(recorded.trials.size());
  sink.events.reserve(recorded.events.size() + 16);
  for (std::size_t tick = 0; !replayed->finished() && tick < 2 * recorded.samples.size(); ++tick) {
    {
      const bead::testing::ScopedAllocationCount counted;
      replayed->tick();
      allocations += counted.count();
    }
    bead::testing::drain(*replayed, sink);
  }
  EXPECT_TRUE(replayed->finished());
  EXPECT_EQ(allocations, 0);
}

}  // namespace
}  // namespace bead::engine
