#include "server/http/work_pool.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>

#include "gate.hpp"

namespace bead::server {
namespace {

using namespace std::chrono_literals;

using bead::test::Gate;

TEST(WorkPool, RunsEveryTaskPosted) {
  WorkPool pool(WorkPoolConfig{3, 100, "test-work"});
  std::atomic<int> ran{0};
  for (int i = 0; i < 50; ++i) ASSERT_TRUE(pool.try_post([&] { ran.fetch_add(1); }));
  ASSERT_TRUE(pool.wait_idle(5s));
  EXPECT_EQ(ran.load(), 50);
}

TEST(WorkPool, RefusesTasksBeyondItsQueueAndCountsThem) {
  WorkPool pool(WorkPoolConfig{1, 2, "test-work"});
  Gate gate;
  std::atomic<int> started{0};
  ASSERT_TRUE(pool.try_post([&] {
    started.fetch_add(1);
    gate.wait();
  }));
  while (started.load() == 0) std::this_thread::yield();
  EXPECT_TRUE(pool.try_post([] {}));
  EXPECT_TRUE(pool.try_post([] {}));
  EXPECT_FALSE(pool.try_post([] {})) << "a third waiting task is one too many";
  const auto figures = pool.figures();
  EXPECT_EQ(figures.running, 1u);
  EXPECT_EQ(figures.queued, 2u);
  EXPECT_EQ(figures.refused, 1u);
  gate.release();
  EXPECT_TRUE(pool.wait_idle(5s));
}

TEST(WorkPool, ShutdownDropsWaitingTasksAndRefusesNewOnes) {
  WorkPool pool(WorkPoolConfig{1, 10, "test-work"});
  Gate gate;
  std::atomic<int> ran{0};
  std::atomic<bool> started{false};
  ASSERT_TRUE(pool.try_post([&] {
    started = true;
    gate.wait();
    ran.fetch_add(1);
  }));
  while (!started.load()) std::this_thread::yield();
  ASSERT_TRUE(pool.try_post([&] { ran.fetch_add(10); }));
  std::thread releaser([&] {
    std::this_thread::sleep_for(50ms);
    gate.release();
  });
  pool.shutdown();  // waits for the running task, drops the waiting one
  releaser.join();
  EXPECT_EQ(ran.load(), 1);
  EXPECT_FALSE(pool.try_post([] {}));
}

TEST(WorkPool, ATaskThatThrowsDoesNotStopThePool) {
  WorkPool pool(WorkPoolConfig{1, 10, "test-work"});
  std::atomic<bool> after{false};
  ASSERT_TRUE(pool.try_post([] { throw std::runtime_error("task failed"); }));
  ASSERT_TRUE(pool.try_post([&] { after = true; }));
  ASSERT_TRUE(pool.wait_idle(5s));
  EXPECT_TRUE(after.load());
}

}  // namespace
}  // namespace bead::server
