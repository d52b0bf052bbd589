#include "engine/therapy/control_worker.hpp"

#include <gtest/gtest.h>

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
