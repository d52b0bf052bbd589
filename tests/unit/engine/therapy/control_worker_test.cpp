#include "engine/therapy/control_worker.hpp"

#include <gtest/gtest.h>
#include <pthread.h>
#include <signal.h>
#include <time.h>

#include <chrono>
#include <thread>
#include <vector>

#include "demo_plan.hpp"
#include "engine/therapy/session_runner.hpp"

namespace bead::engine {
namespace {

std::shared_ptr<Session> started_session(Pacing pacing) {
  SessionConfig config;
  config.pacing = pacing;
  auto s = std::make_shared<Session>(
      config, MovementSchedule::from_plan(bead::testing::demo_plan()), PatientModel{});
  EXPECT_TRUE(s->request(SessionCommand::start));
  return s;
}

void drain(Session& s) {
  Sample sample;
  while (s.samples().pop(sample)) {
  }
  TrialRecord trial;
  while (s.trials().pop(trial)) {
  }
  SessionEvent event;
  while (s.events().pop(event)) {
  }
}

void run_for(const std::vector<std::shared_ptr<Session>>& sessions, std::chrono::milliseconds t) {
  const auto end = std::chrono::steady_clock::now() + t;
  while (std::chrono::steady_clock::now() < end) {
    for (const auto& s : sessions) drain(*s);
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

TEST(ControlWorker, RecordsEveryRealtimeTickOfEachSessionAndOfTheWorker) {
  ControlWorkerConfig config;
  config.realtime_priority = 0;
  ControlWorker worker(config);
  auto a = started_session(Pacing::realtime);
  auto b = started_session(Pacing::realtime);
  worker.add(a);
  worker.add(b);
  run_for({a, b}, std::chrono::milliseconds(300));
  const auto sa = a->timing().snapshot();
  const auto sb = b->timing().snapshot();
  const auto sw = worker.timing().snapshot();
  // About 300 ticks each at 1 kHz (the machine may be loaded: at least a third of them).
  EXPECT_GE(sa.ticks, 100u);
  EXPECT_LE(sa.ticks, 400u);
  EXPECT_EQ(sa.ticks, sa.lateness.count);
  EXPECT_EQ(sa.ticks, sa.duration.count);
  EXPECT_LE(sa.ticks, a->ticks());
  EXPECT_GE(sw.ticks, sa.ticks + sb.ticks);
  EXPECT_LE(sa.deadline_misses, sa.ticks);
  EXPECT_GT(sa.duration.max_ns, 0);
  EXPECT_EQ(worker.deadline_misses(), sw.deadline_misses);
  // One wake-up per period, each the lateness of that period's first tick.
  const auto wake = worker.wake_lateness();
  EXPECT_GE(wake.count, 100u);
  EXPECT_LE(wake.count, sa.ticks + 2);
  EXPECT_LE(wake.max_ns, sw.lateness.max_ns);
  (void)a->request(SessionCommand::stop);
  (void)b->request(SessionCommand::stop);
  run_for({a, b}, std::chrono::milliseconds(300));
  EXPECT_TRUE(a->finished());
  EXPECT_EQ(worker.load(), 0u);
}

TEST(ControlWorker, TicksTheSessionsWithAStopPendingFirst) {
  std::vector<std::shared_ptr<Session>> owned;
  for (int i = 0; i < 4; ++i) owned.push_back(started_session(Pacing::realtime));
  std::vector<Session*> order;
  std::vector<Session*> rest;
  tick_order(owned, order, rest);
  EXPECT_EQ(order, (std::vector<Session*>{owned[0].get(), owned[1].get(), owned[2].get(),
                                          owned[3].get()}));
  // Not attached, so no tick honours these: the requests stay pending.
  ASSERT_TRUE(owned[3]->request(SessionCommand::estop));
  ASSERT_TRUE(owned[1]->request(SessionCommand::stop));
  ASSERT_TRUE(owned[2]->request(SessionCommand::pause));  // not a stop: keeps its place
  EXPECT_TRUE(owned[3]->stop_pending());
  EXPECT_FALSE(owned[2]->stop_pending());
  tick_order(owned, order, rest);
  EXPECT_EQ(order, (std::vector<Session*>{owned[1].get(), owned[3].get(), owned[0].get(),
                                          owned[2].get()}));
}

TEST(ControlWorker, AnEStopIsHonouredWhileTheWorkersOtherSessionsRunOn) {
  ControlWorkerConfig config;
  config.realtime_priority = 0;
  ControlWorker worker(config);
  std::vector<std::shared_ptr<Session>> sessions;
  for (int i = 0; i < 8; ++i) {
    sessions.push_back(started_session(Pacing::realtime));
    worker.add(sessions.back());
  }
  run_for(sessions, std::chrono::milliseconds(100));
  ASSERT_TRUE(sessions.back()->request(SessionCommand::estop));
  run_for(sessions, std::chrono::milliseconds(50));
  EXPECT_EQ(sessions.back()->state(), SessionState::aborted);
  EXPECT_TRUE(sessions.back()->estop_latency().has_value());
  EXPECT_FALSE(sessions.back()->stop_pending());
  EXPECT_EQ(sessions.front()->state(), SessionState::running);
  for (const auto& s : sessions) (void)s->request(SessionCommand::stop);
  run_for(sessions, std::chrono::milliseconds(400));
}

// A stall of the calling thread, as a host's stall of its vCPU: the worker neither ticks nor
// sleeps through it.
void stall_20ms(int) {
  timespec t{0, 20'000'000};
  while (nanosleep(&t, &t) != 0) {
  }
}

struct CoverRun {
  std::uint64_t covered = 0, misses = 0, ticks = 0;
  double elapsed_ms = 0;
};

// Worker a owns four sessions, b none; a is stalled 10 times for 20 ms.
CoverRun run_with_stalls(double cover_at) {
  struct sigaction action {};
  action.sa_handler = stall_20ms;
  sigemptyset(&action.sa_mask);
  struct sigaction before {};
  sigaction(SIGUSR1, &action, &before);

  WorkerGroup group(2, WorkerGroup::period_of(1000.0));
  ControlWorkerConfig config;
  config.realtime_priority = 0;
  config.cover_at = cover_at;
  ControlWorker a(config, &group);
  ControlWorker b(config, &group);
  std::vector<std::shared_ptr<Session>> sessions;
  for (int i = 0; i < 4; ++i) {
    sessions.push_back(started_session(Pacing::realtime));
    a.add(sessions.back());
  }
  run_for(sessions, std::chrono::milliseconds(100));
  const auto misses_before = sessions[0]->deadline_misses();
  const auto ticks_before = sessions[0]->ticks();
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < 10; ++i) {
    pthread_kill(a.native_handle(), SIGUSR1);
    run_for(sessions, std::chrono::milliseconds(40));
  }
  CoverRun r;
  r.elapsed_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  r.ticks = sessions[0]->ticks() - ticks_before;
  r.misses = sessions[0]->deadline_misses() - misses_before;
  r.covered = b.covered_ticks();
  EXPECT_EQ(a.covered_ticks(), 0u);  // b was never late with no sessions of its own
  for (const auto& s : sessions) (void)s->request(SessionCommand::stop);
  run_for(sessions, std::chrono::milliseconds(400));
  EXPECT_TRUE(sessions[0]->finished());
  a.stop();
  b.stop();
  sigaction(SIGUSR1, &before, nullptr);
  return r;
}

TEST(ControlWorker, APeerTicksTheSessionsOfAStalledWorker) {
  const CoverRun r = run_with_stalls(0.5);
  // 10 stalls of 20 ms: about 200 periods of each of the 4 sessions ticked by b (at least half,
  // on a loaded machine), and few misses (each stall costs at most the tick it interrupted).
  EXPECT_GE(r.covered, 4u * 100u);
  EXPECT_LT(r.misses, 100u);
  // One tick per period, whoever ran it: none lost, none twice.
  EXPECT_LE(static_cast<double>(r.ticks), r.elapsed_ms + 2.0);
  EXPECT_GE(static_cast<double>(r.ticks), r.elapsed_ms * 0.9);
}

TEST(ControlWorker, WithoutCoverAStalledWorkersSessionsMissTheirPeriods) {
  const CoverRun r = run_with_stalls(1.0);
  EXPECT_EQ(r.covered, 0u);
  // Each stall: about 20 periods late (caught up by ticking on at once, each tick a miss).
  EXPECT_GE(r.misses, 10u * 10u);
}

TEST(ControlWorker, SpinningBeforeTheDeadlineKeepsTheRate) {
  ControlWorkerConfig config;
  config.realtime_priority = 0;
  config.spin_us = 200;
  ControlWorker worker(config);
  auto s = started_session(Pacing::realtime);
  worker.add(s);
  run_for({s}, std::chrono::milliseconds(300));
  const auto t = s->timing().snapshot();
  EXPECT_GE(t.ticks, 100u);
  EXPECT_LE(t.ticks, 400u);  // no tick before its period (about 300 in 300 ms)
  EXPECT_EQ(t.lateness.count, t.ticks);
  (void)s->request(SessionCommand::stop);
  run_for({s}, std::chrono::milliseconds(300));
}

TEST(ControlWorker, FastPacingRecordsDurationsButNoLatenessOrMisses) {
  ControlWorker worker(ControlWorkerConfig{Pacing::fast});
  auto s = started_session(Pacing::fast);
  worker.add(s);
  run_for({s}, std::chrono::milliseconds(200));
  const auto t = s->timing().snapshot();
  EXPECT_GT(t.ticks, 0u);
  EXPECT_EQ(t.duration.count, t.ticks);
  EXPECT_EQ(t.lateness.count, 0u);
  EXPECT_EQ(t.deadline_misses, 0u);
}

TEST(SessionRunner, DefaultsToOneRealtimeWorkerPerCoreAndSpreadsSessionsByLoad) {
  SessionRunnerConfig config;
  config.realtime_priority = 0;
  config.realtime_workers = 2;
  SessionRunner runner(config);
  EXPECT_EQ(runner.realtime_workers(), 2u);
  std::vector<std::shared_ptr<Session>> sessions;
  for (int i = 0; i < 4; ++i) {
    sessions.push_back(started_session(Pacing::realtime));
    runner.run(sessions.back());
  }
  const auto stats = runner.stats();
  ASSERT_EQ(stats.size(), 3u);  // two realtime workers and the fast one
  EXPECT_EQ(stats[0].sessions, 2u);
  EXPECT_EQ(stats[1].sessions, 2u);
  EXPECT_EQ(stats[2].pacing, Pacing::fast);
  for (const auto& s : sessions) (void)s->request(SessionCommand::stop);
  run_for(sessions, std::chrono::milliseconds(400));

  SessionRunner defaults(SessionRunnerConfig{0, 1000.0, 0, 0});
  EXPECT_EQ(defaults.realtime_workers(), std::max(1u, std::thread::hardware_concurrency()));
}

}  // namespace
}  // namespace bead::engine
