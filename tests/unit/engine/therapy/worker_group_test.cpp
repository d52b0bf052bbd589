#include "engine/therapy/worker_group.hpp"

#include <gtest/gtest.h>
#include <pthread.h>

#include <string>

#include "engine/therapy/control_worker.hpp"

namespace bead::engine {
namespace {

TEST(WorkerGroup, PeriodsAreOneGridFromTheEpoch) {
  const WorkerGroup group(2, WorkerGroup::period_of(1000.0));
  EXPECT_EQ(group.period(), std::chrono::milliseconds(1));
  const auto t0 = group.start_of(0);
  EXPECT_EQ(group.start_of(5) - t0, std::chrono::milliseconds(5));
  EXPECT_EQ(group.period_at(t0), 0);
  EXPECT_EQ(group.period_at(t0 + std::chrono::microseconds(999)), 0);
  EXPECT_EQ(group.period_at(t0 + std::chrono::microseconds(1000)), 1);
  EXPECT_EQ(group.period_at(group.start_of(1234) + std::chrono::microseconds(500)), 1234);
  EXPECT_EQ(WorkerGroup::period_of(2500.0), std::chrono::microseconds(400));
}

TEST(WorkerGroup, TakesWorkersUpToItsCapacity) {
  WorkerGroup group(2, WorkerGroup::period_of(1000.0));
  EXPECT_EQ(group.size(), 0u);
  ControlWorkerConfig config;
  config.realtime_priority = 0;
  ControlWorker a(config, &group);
  ControlWorker b(config, &group);
  ControlWorker c(config, &group);  // the group is full: c runs on its own
  ASSERT_EQ(group.size(), 2u);
  EXPECT_EQ(group.worker(0), &a);
  EXPECT_EQ(group.worker(1), &b);
  // Named by their place in the group, for top -H.
  auto name_of = [](ControlWorker& w) {
    char name[16] = {};
    EXPECT_EQ(pthread_getname_np(w.native_handle(), name, sizeof name), 0);
    return std::string(name);
  };
  EXPECT_EQ(name_of(a), "bead-rt0");
  EXPECT_EQ(name_of(b), "bead-rt1");
  EXPECT_EQ(name_of(c), "bead-rt0");
  // No stop() here: c goes first (on its own), then b, whose destructor stops a too, since a
  // reads b until it has stopped.
}

}  // namespace
}  // namespace bead::engine
