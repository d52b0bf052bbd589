#include "server/live/realtime_boost.hpp"

#include <gtest/gtest.h>
#include <pthread.h>

#include <thread>

namespace bead::server {
namespace {

struct Policy {
  int policy = -1;
  int priority = -1;
};

Policy current() {
  Policy p;
  sched_param param{};
  pthread_getschedparam(pthread_self(), &p.policy, &param);
  p.priority = param.sched_priority;
  return p;
}

bool may_use_fifo() {
  sched_param param{};
  param.sched_priority = 1;
  if (pthread_setschedparam(pthread_self(), SCHED_FIFO, &param) != 0) return false;
  param.sched_priority = 0;
  pthread_setschedparam(pthread_self(), SCHED_OTHER, &param);
  return true;
}

// Each case in a thread of its own, so that the test runner's thread keeps its policy.
template <typename F>
void in_thread(F f) {
  std::thread(f).join();
}

TEST(RealtimeBoost, RaisesTheThreadForItsLifeThenPutsItsPolicyBack) {
  in_thread([] {
    const Policy before = current();
    ASSERT_EQ(before.policy, SCHED_OTHER);
    const bool permitted = may_use_fifo();
    {
      RealtimeBoost boost(30);
      EXPECT_EQ(boost.active(), permitted);
      if (permitted) {
        EXPECT_EQ(current().policy, SCHED_FIFO);
        EXPECT_EQ(current().priority, 30);
      } else {
        EXPECT_EQ(current().policy, SCHED_OTHER);
      }
    }
    EXPECT_EQ(current().policy, SCHED_OTHER);
    EXPECT_EQ(current().priority, before.priority);
  });
}

TEST(RealtimeBoost, LeavesAThreadAlreadyHigherAndDoesNothingForPriorityZero) {
  in_thread([] {
    {
      RealtimeBoost none(0);
      EXPECT_FALSE(none.active());
      EXPECT_EQ(current().policy, SCHED_OTHER);
    }
    if (!may_use_fifo()) GTEST_SKIP() << "SCHED_FIFO is not permitted here";
    sched_param param{};
    param.sched_priority = 40;
    ASSERT_EQ(pthread_setschedparam(pthread_self(), SCHED_FIFO, &param), 0);
    {
      RealtimeBoost lower(30);
      EXPECT_FALSE(lower.active());
      EXPECT_EQ(current().priority, 40);
    }
    EXPECT_EQ(current().policy, SCHED_FIFO);
    EXPECT_EQ(current().priority, 40);
  });
}

}  // namespace
}  // namespace bead::server
