#include "engine/therapy/session.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <thread>
#include <vector>

#include "allocation_counter.hpp"
#include "demo_plan.hpp"
#include "mixed_session.hpp"
#include "session_recording.hpp"

namespace bead::engine {
namespace {

using bead::testing::demo_plan;
using bead::testing::Recording;
using bead::testing::run_session;

PatientModel limp_patient() {
  PatientModel p;
  p.seed = 7;
  return p;
}

Recording run_demo(PatientModel patient = limp_patient()) {
  Session s(SessionConfig{}, MovementSchedule::from_plan(demo_plan()), patient);
  return run_session(s, [](Session&, std::uint64_t) {});
}

TEST(Session, PassiveDemoWithLimpPatientTracksTheBeadAndCompletes) {
  const Recording run = run_demo();
  ASSERT_FALSE(run.samples.empty());
  ASSERT_FALSE(run.events.empty());
  EXPECT_EQ(run.events.back().kind, SessionEventKind::state_changed);
  EXPECT_EQ(run.events.back().state, SessionState::completed);
  // 8 movements of 0.5 s rest and 1.5 s; each settles at its target within a few ticks.
  EXPECT_NEAR(run.events.back().t_s, 16.0, 0.05);
  ASSERT_EQ(run.trials.size(), 8u);
  double sum_sq = 0.0;
  std::size_t n = 0;
  for (const Sample& s : run.samples) {
    if (s.state != SessionState::running) continue;
    sum_sq += (s.hand_position - s.bead_position).squaredNorm();
    ++n;
  }
  const double rms = std::sqrt(sum_sq / static_cast<double>(n));
  EXPECT_LT(rms, 0.005) << "hand-bead RMS over the session, m";
  for (const TrialRecord& t : run.trials) {
    EXPECT_TRUE(t.completed);
    EXPECT_EQ(t.outcome, TrialOutcome::reached) << "trial " << t.index;
    EXPECT_EQ(t.kind, ExerciseKind::point_to_point);
    EXPECT_EQ(t.mode, TherapyMode::passive);
    EXPECT_EQ(t.selected_target, 0);
    EXPECT_LT(t.rms_hand_bead_m, 0.005) << "trial " << t.index;
    EXPECT_GT(t.movement_time_s, 0.5) << "trial " << t.index;
    EXPECT_LT(t.movement_time_s, 2.0) << "trial " << t.index;
    EXPECT_LT(t.endpoint_error_m, 0.005) << "trial " << t.index;
  }
}

TEST(Session, SamplesAreAtTheControlRateWithIncreasingTime) {
  const Recording run = run_demo();
  for (std::size_t i = 1; i < run.samples.size(); ++i)
    ASSERT_NEAR(run.samples[i].t_s - run.samples[i - 1].t_s, 0.001, 1e-12) << i;
  // 16 s of plan and the settling; a completed session records no run-out.
  EXPECT_NEAR(static_cast<double>(run.samples.size()), 16000.0, 50.0);
}

TEST(Session, SamePlanPatientAndSeedGiveTheSameSamples) {
  const Recording a = run_demo();
  const Recording b = run_demo();
  ASSERT_EQ(a.samples.size(), b.samples.size());
  EXPECT_EQ(bead::testing::sample_hash(a.samples), bead::testing::sample_hash(b.samples));
  EXPECT_EQ(0, std::memcmp(a.samples.back().hand_position.data(),
                           b.samples.back().hand_position.data(), 3 * sizeof(double)));
}

TEST(Session, ATrialRecordFollowsEverySampleOfItsTrial) {
  // As in the server: one thread ticks, another drains records and then samples. Once a record is
  // taken, every sample of its trial must be in the ring, so none turns up in a later drain.
  Session s(SessionConfig{}, MovementSchedule::from_plan(demo_plan()), limp_patient());
  std::thread control([&s] {
    s.attach();
    if (!s.request(SessionCommand::start).ok()) return;
    for (int tick = 0; !s.finished() && tick < 200'000; ++tick) s.tick();
  });
  std::int32_t last_recorded = -1;
  std::size_t trials = 0;
  bool late_sample = false;
  bool finished = false;
  while (!finished) {
    finished = s.finished();
    std::int32_t recorded_now = last_recorded;
    TrialRecord trial;
    while (s.trials().pop(trial)) {
      recorded_now = trial.index;
      ++trials;
    }
    Sample sample;
    while (s.samples().pop(sample))
      if (sample.trial_index >= 0 && sample.trial_index <= last_recorded) late_sample = true;
    last_recorded = recorded_now;
  }
  control.join();
  EXPECT_FALSE(late_sample) << "a sample of a trial came after the drain that took its record";
  EXPECT_EQ(trials, 8u);
}

TEST(Session, EstopCommandsZeroForceAtTheNextTickAndAborts) {
  Session s(SessionConfig{}, MovementSchedule::from_plan(demo_plan()), PatientModel{});
  const std::uint64_t estop_tick = 1200;  // in the middle of the first reach
  const Recording run = run_session(s, [&](Session& session, std::uint64_t tick) {
    if (tick == estop_tick) {
      EXPECT_TRUE(session.request(SessionCommand::estop).ok());
    }
  });
  ASSERT_GT(run.samples.size(), estop_tick);
  EXPECT_GT(run.samples[estop_tick - 1].command_force.norm(), 0.0);
  for (std::size_t i = estop_tick; i < run.samples.size(); ++i) {
    ASSERT_EQ(run.samples[i].state, SessionState::aborted) << i;
    ASSERT_EQ(run.samples[i].command_force.norm(), 0.0) << i;
  }
  EXPECT_EQ(s.state(), SessionState::aborted);
  // The open trial is closed as not completed.
  ASSERT_FALSE(run.trials.empty());
  EXPECT_FALSE(run.trials.back().completed);
  // A finished session refuses further commands.
  EXPECT_EQ(s.request(SessionCommand::resume).error().code, "invalid_transition");
}

TEST(Session, TheEstopLatencyRunsFromTheRequestsArrivalToTheTickThatHonoursIt) {
  Session s(SessionConfig{}, MovementSchedule::from_plan(demo_plan()), PatientModel{});
  std::chrono::steady_clock::time_point arrival;
  const Recording run = run_session(s, [&](Session& session, std::uint64_t tick) {
    if (tick == 1200) {
      EXPECT_FALSE(session.estop_latency());
      // Arrived 3 ms ago (e.g. waiting for the token check).
      arrival = std::chrono::steady_clock::now() - std::chrono::milliseconds(3);
      EXPECT_TRUE(session.request(SessionCommand::estop, arrival).ok());
      EXPECT_FALSE(session.estop_latency()) << "not before the tick honours it";
    }
    if (tick == 1300) {
      // A second e-stop changes nothing: the first is the one timed.
      EXPECT_FALSE(session.request(SessionCommand::estop).ok());
    }
  });
  const auto latency = s.estop_latency();
  ASSERT_TRUE(latency);
  EXPECT_GE(latency->count(), 3'000'000);
  EXPECT_LT(latency->count(), 3'000'000'000);
  EXPECT_EQ(run.samples[1200].command_force.norm(), 0.0);

  // A session that ends otherwise has none.
  Session stopped(SessionConfig{}, MovementSchedule::from_plan(demo_plan()), PatientModel{});
  run_session(stopped, [&](Session& session, std::uint64_t tick) {
    if (tick == 500) {
      EXPECT_TRUE(session.request(SessionCommand::stop).ok());
    }
  });
  EXPECT_FALSE(stopped.estop_latency());
}

TEST(Session, PauseHoldsTheBeadAndPlanTime) {
  Session s(SessionConfig{}, MovementSchedule::from_plan(demo_plan()), PatientModel{});
  Recording run = run_session(s, [](Session& session, std::uint64_t tick) {
    if (tick == 1000) {
      EXPECT_TRUE(session.request(SessionCommand::pause).ok());
    }
    if (tick == 3000) {
      EXPECT_TRUE(session.request(SessionCommand::resume).ok());
    }
  });
  // The bead eases to a standstill within the 0.3 s ramp, then holds.
  const Sample& paused_start = run.samples[1400];
  const Sample& paused_end = run.samples[2999];
  EXPECT_EQ(paused_start.state, SessionState::paused);
  EXPECT_EQ(paused_end.state, SessionState::paused);
  EXPECT_EQ(paused_start.bead_position, paused_end.bead_position);
  EXPECT_LT((paused_end.hand_position - paused_end.bead_position).norm(), 0.002);
  // Two seconds of pause make the session two seconds longer.
  EXPECT_NEAR(static_cast<double>(run.samples.size()), 18000.0, 50.0);
  EXPECT_EQ(s.state(), SessionState::completed);
  // Pausing and resuming in mid-movement never steps the bead's velocity.
  double max_step = 0.0;
  for (std::size_t i = 1100; i + 1 < 3600; ++i) {
    const Eigen::Vector3d v0 = (run.samples[i].bead_position - run.samples[i - 1].bead_position);
    const Eigen::Vector3d v1 = (run.samples[i + 1].bead_position - run.samples[i].bead_position);
    max_step = std::max(max_step, (v1 - v0).norm() / (0.001 * 0.001));
  }
  EXPECT_LT(max_step, 5.0) << "largest bead acceleration around pause and resume, m/s^2";
}

// A patient told to wait stops pushing, and the robot's hold does not build up force against
// them: pausing in any kind and mode of the mixed plan, with a patient strong enough to push
// 24 N, the arm is held with a few newtons, and the force eases into the hold no faster than it
// changes while the session runs.
TEST(Session, APauseHoldsTheArmWithoutBuildingUpForce) {
  const Plan plan = bead::testing::mixed_plan();
  for (std::uint64_t at : {5000u, 6500u, 9500u, 18500u}) {
    Session s(SessionConfig{}, MovementSchedule::from_plan(plan), bead::testing::patient(0.6, 7));
    Recording run = run_session(s, [at](Session& session, std::uint64_t tick) {
      if (tick == at) {
        EXPECT_TRUE(session.request(SessionCommand::pause).ok());
      }
      if (tick == at + 4000) {
        EXPECT_TRUE(session.request(SessionCommand::resume).ok());
      }
    });
    ASSERT_GT(run.samples.size(), at + 4000);
    double held_max = 0.0;
    double step_max = 0.0;
    for (std::size_t i = at; i < at + 4000; ++i) {
      if (i >= at + 1000) held_max = std::max(held_max, run.samples[i].interaction_force.norm());
      step_max = std::max(step_max,
                          (run.samples[i].command_force - run.samples[i - 1].command_force).norm());
    }
    EXPECT_LT(held_max, 5.0) << "the arm's force while held, N, pause at tick " << at;
    double running_step_max = 0.0;  // the same over the rest of the session
    for (std::size_t i = 1; i < run.samples.size(); ++i) {
      if (i >= at && i < at + 4000) continue;
      if (run.samples[i].state != SessionState::running) continue;
      running_step_max =
          std::max(running_step_max,
                   (run.samples[i].command_force - run.samples[i - 1].command_force).norm());
    }
    EXPECT_LE(step_max, running_step_max)
        << "the largest change of the robot's force in one tick while pausing, N, pause at " << at;
    EXPECT_EQ(s.state(), SessionState::completed) << "the session goes on after the resume";
  }
}

// A person at a patient screen: their push is the patient's force while it is fresh, and
// nothing once it is older than kHumanInputMaxAgeS or the screen's socket has closed.
TEST(Session, AHumanPatientPushesWithTheScreensInputUntilItGoesStale) {
  Exercise e;
  e.targets = {Eigen::Vector3d(0.12, 0, 0)};
  e.rest_s = 3.0;  // the robot holds the hand at the start meanwhile
  PatientModel person;
  person.kind = PatientKind::human;
  person.strength = 1.0;
  Session s(SessionConfig{}, MovementSchedule::from_plan(Plan{{e}}), person);
  ASSERT_TRUE(s.patient_is_human());
  s.human_input().connect();
  const Eigen::Vector3d push(0, 20, 0);
  Recording run = run_session(
      s,
      [&](Session& session, std::uint64_t tick) {
        if (tick < 1000)
          session.human_input().write(push, static_cast<std::int64_t>(tick), session.ticks());
        if (tick == 2500) session.human_input().disconnect();
      },
      2600);
  ASSERT_GE(run.samples.size(), 2500u);
  // Held by the robot, the hand presses on the handle with the person's push...
  EXPECT_GT(std::abs(run.samples[990].interaction_force.y()), 12.0);
  // ...and 100 ms after the last frame, and a settle, no longer.
  EXPECT_LT(std::abs(run.samples[1300].interaction_force.y()), 3.0);
  // Each sample names the frame its tick applied, and none once the input is stale.
  EXPECT_GE(run.samples[990].input_seq, 985);
  EXPECT_LE(run.samples[990].input_seq, 990);
  EXPECT_EQ(run.samples[1300].input_seq, -1);
  // The socket's opening and closing are events.
  int connected = 0, ended = 0;
  for (const auto& ev : run.events) {
    connected += ev.kind == SessionEventKind::input_connected;
    ended += ev.kind == SessionEventKind::input_ended;
  }
  EXPECT_EQ(connected, 1);
  EXPECT_EQ(ended, 1);
}

TEST(Session, AHumanPatientsPushIsCappedAndScaledByStrength) {
  PatientModel weak;
  weak.kind = PatientKind::human;
  weak.strength = 0.5;
  weak.input_cap_n = 10.0;
  PatientMotor motor(weak);
  motor.set_human_push(Eigen::Vector3d(8, 0, 0));
  const PatientCue none;
  EXPECT_NEAR(motor.force(0, 0.001, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), none).x(),
              4.0, 1e-12);
  motor.set_human_push(Eigen::Vector3d(0, 100, 0));
  EXPECT_NEAR(motor.force(0, 0.001, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), none).norm(),
              10.0, 1e-12);
  EXPECT_EQ(motor.choose(3), -1) << "a person's intent is not known";
}

// The whole tick (commands, bead, spring, limits, device step, trial tracking, rings) never
// reaches operator new, through every movement, a pause, a resume and the end.
TEST(Session, TicksAllocateNothing) {
  Session s(SessionConfig{}, MovementSchedule::from_plan(demo_plan()), PatientModel{});
  s.attach();
  ASSERT_TRUE(s.request(SessionCommand::start).ok());
  long allocations = 0;
  Sample sample;
  TrialRecord trial;
  SessionEvent event;
  for (std::uint64_t tick = 0; !s.finished() && tick < 40'000; ++tick) {
    if (tick == 3000) {
      EXPECT_TRUE(s.request(SessionCommand::pause).ok());
    }
    if (tick == 4000) {
      EXPECT_TRUE(s.request(SessionCommand::resume).ok());
    }
    {
      const bead::testing::ScopedAllocationCount counted;
      s.tick();
      allocations += counted.count();
    }
    while (s.samples().pop(sample)) {
    }
    while (s.trials().pop(trial)) {
    }
    while (s.events().pop(event)) {
    }
  }
  EXPECT_TRUE(s.finished());
  EXPECT_EQ(allocations, 0);
}

// Commands accepted within one period act in the order they were accepted.
TEST(Session, CommandsWithinOnePeriodAreAllHonoured) {
  {
    Session s(SessionConfig{}, MovementSchedule::from_plan(demo_plan()), PatientModel{});
    s.attach();
    ASSERT_TRUE(s.request(SessionCommand::start).ok());
    ASSERT_TRUE(s.request(SessionCommand::estop).ok());
    s.tick();
    EXPECT_EQ(s.state(), SessionState::aborted);
  }
  {
    Session s(SessionConfig{}, MovementSchedule::from_plan(demo_plan()), PatientModel{});
    s.attach();
    ASSERT_TRUE(s.request(SessionCommand::start).ok());
    s.tick();
    ASSERT_TRUE(s.request(SessionCommand::pause).ok());
    ASSERT_TRUE(s.request(SessionCommand::resume).ok());
    s.tick();
    EXPECT_EQ(s.state(), SessionState::running);
    EXPECT_TRUE(s.request(SessionCommand::pause).ok()) << "pause works again at once";
    s.tick();
    EXPECT_EQ(s.state(), SessionState::paused);
    ASSERT_TRUE(s.request(SessionCommand::stop).ok());
    s.tick();
    EXPECT_EQ(s.state(), SessionState::stopped);
  }
}

// A consumer that stops draining loses samples, never ticks; the loss is one counted event.
TEST(Session, FullSampleRingIsCountedAndReportedOnce) {
  Session s(SessionConfig{}, MovementSchedule::from_plan(demo_plan()), PatientModel{});
  s.attach();
  ASSERT_TRUE(s.request(SessionCommand::start).ok());
  const std::size_t capacity = SampleRing::capacity();
  for (std::size_t i = 0; i < capacity + 500; ++i) s.tick();
  EXPECT_EQ(s.ticks(), capacity + 500);
  EXPECT_EQ(s.sample_overflows(), 500u);
  Sample sample;
  while (s.samples().pop(sample)) {
  }
  s.tick();  // accepted again: the run of losses is reported
  std::vector<SessionEvent> overflows;
  SessionEvent event;
  while (s.events().pop(event))
    if (event.kind == SessionEventKind::telemetry_overflow) overflows.push_back(event);
  ASSERT_EQ(overflows.size(), 1u);
  EXPECT_DOUBLE_EQ(overflows[0].value, 500.0);
  EXPECT_NEAR(overflows[0].t_s, static_cast<double>(capacity) * 0.001, 1e-9);
}

TEST(Session, RefusesInvalidRequests) {
  Session s(SessionConfig{}, MovementSchedule::from_plan(demo_plan()), PatientModel{});
  EXPECT_EQ(s.request(SessionCommand::pause).error().code, "invalid_transition");
  EXPECT_TRUE(s.request(SessionCommand::start).ok());
  EXPECT_EQ(s.request(SessionCommand::start).error().code, "invalid_transition");
  EXPECT_TRUE(s.request(SessionCommand::pause).ok());
  EXPECT_EQ(s.request(SessionCommand::pause).error().code, "invalid_transition");
}

}  // namespace
}  // namespace bead::engine

namespace bead::engine {
namespace {

// With the robot's spring off (assistance 0) only the patient can move the hand: a healthy
// patient reaches every target by itself, a limp one stays where it is.
double worst_endpoint_error_without_assistance(const PatientModel& patient) {
  Plan plan = bead::testing::demo_plan();
  plan.exercises[0].assistance = 0.0;
  plan.exercises[0].rest_s = 1.0;  // time to settle before each endpoint is measured
  Session s(SessionConfig{}, MovementSchedule::from_plan(plan), patient);
  const Recording run = run_session(s, [](Session&, std::uint64_t) {});
  EXPECT_EQ(run.trials.size(), 8u);
  double worst = 0.0;
  for (const TrialRecord& t : run.trials) worst = std::max(worst, t.endpoint_error_m);
  return worst;
}

TEST(Session, AHealthyPatientReachesTheTargetsWithoutAssistanceAndALimpOneDoesNot) {
  PatientModel healthy = limp_patient();
  healthy.strength = 1.0;
  healthy.reaction_time_s = 0.2;
  EXPECT_LT(worst_endpoint_error_without_assistance(healthy), 0.02);
  EXPECT_GT(worst_endpoint_error_without_assistance(limp_patient()), 0.08);
}

}  // namespace
}  // namespace bead::engine

namespace bead::engine {
namespace {

// With a wide soft wall (0.07 m) the demo's first target (0.34 m from the column axis, 0.06 m
// from the inner limit) lies 0.01 m deep in the wall's band: the wall acts, the samples carry
// its flag, one workspace_wall event per entry records the depth, and the force cap still holds.
TEST(Session, TheSoftWallActsNearAWorkspaceLimitAndIsASafetyEvent) {
  SessionConfig config;
  config.wall.margin_m = 0.07;
  Session s(config, MovementSchedule::from_plan(demo_plan()), limp_patient());
  const Recording run = run_session(s, [](Session&, std::uint64_t) {});
  std::size_t flagged = 0;
  double furthest_x = -1.0;
  for (const Sample& sample : run.samples) {
    if (sample.safety_flags & kWorkspaceWall) ++flagged;
    furthest_x = std::max(furthest_x, sample.hand_position.x());
    ASSERT_LE(sample.command_force.norm(), config.robot.force_cap_n + 1e-9);
  }
  EXPECT_GT(flagged, 100u);
  std::size_t events = 0;
  for (const SessionEvent& e : run.events) {
    if (e.kind != SessionEventKind::workspace_wall) continue;
    ++events;
    EXPECT_GT(e.value, 0.0);
    EXPECT_LE(e.value, 0.0101);
  }
  EXPECT_GE(events, 2u);  // the first target is visited twice
  // The wall (from x = 0.46 - 0.35 = 0.11) holds the hand short of the target at x = 0.12: spring
  // 1000 N/m against wall 2000 N/m balance at x = 0.1133.
  EXPECT_GT(furthest_x, 0.11);
  EXPECT_LT(furthest_x, 0.116);
  const Recording free_run = run_demo();
  for (const Sample& sample : free_run.samples) ASSERT_EQ(sample.safety_flags & kWorkspaceWall, 0);
}

}  // namespace
}  // namespace bead::engine

namespace bead::engine {
namespace {

// The HapticMaster's own loop rate: the same plan at 2.5 kHz completes with samples every
// 0.4 ms and tracks as well as at 1 kHz.
TEST(Session, RunsAtTwoAndAHalfKilohertz) {
  SessionConfig config;
  config.control_rate_hz = 2500.0;
  Session s(config, MovementSchedule::from_plan(demo_plan()), limp_patient());
  const Recording run = run_session(s, [](Session&, std::uint64_t) {});
  EXPECT_EQ(s.state(), SessionState::completed);
  ASSERT_GT(run.samples.size(), 2u);
  for (std::size_t i = 1; i < run.samples.size(); ++i)
    ASSERT_NEAR(run.samples[i].t_s - run.samples[i - 1].t_s, 0.0004, 1e-12) << i;
  EXPECT_NEAR(static_cast<double>(run.samples.size()), 16.0 * 2500.0, 125.0);
  ASSERT_EQ(run.trials.size(), 8u);
  for (const TrialRecord& t : run.trials) EXPECT_LT(t.endpoint_error_m, 0.005) << t.index;
}

}  // namespace
}  // namespace bead::engine
