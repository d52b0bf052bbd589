#pragma once

#include <memory>
#include <vector>

#include "engine/therapy/control_worker.hpp"

namespace bead::engine {

struct SessionRunnerConfig {
  unsigned realtime_workers = 0;  // 0: one per core
  double rate_hz = 1000.0;
  int spin_us = ControlWorkerConfig{}.spin_us;  // see ControlWorkerConfig
  int realtime_priority = ControlWorkerConfig{}.realtime_priority;
  double cover_at = ControlWorkerConfig{}.cover_at;  // see ControlWorkerConfig
};

// What one control worker has done, for /metrics.
struct WorkerStats {
  std::size_t index = 0;
  Pacing pacing = Pacing::realtime;
  std::size_t sessions = 0;  // owned now (or on their way in)
  std::uint64_t periods = 0;
  bool realtime_priority = false;
  TickTiming::Snapshot timing;
  LatencyHistogram::Snapshot wake_lateness;  // realtime workers only
  std::uint64_t covered_ticks = 0;           // of its peers' sessions (in timing too)
};

// The pool of control workers: realtime sessions spread over the realtime workers by load (the
// one owning the fewest sessions gets the next), the workers in one WorkerGroup so that each
// covers for a late peer; fast sessions share one worker that never sleeps.
class SessionRunner {
 public:
  explicit SessionRunner(SessionRunnerConfig config = {});
  ~SessionRunner();  // stops every worker before destroying any
  SessionRunner(const SessionRunner&) = delete;
  SessionRunner& operator=(const SessionRunner&) = delete;
  void run(std::shared_ptr<Session> session);
  std::uint64_t deadline_misses() const;
  std::uint64_t periods() const;
  std::size_t realtime_workers() const { return realtime_.size(); }
  // The realtime workers in order, then the fast one.
  std::vector<WorkerStats> stats() const;

 private:
  std::unique_ptr<WorkerGroup> group_;  // outlives the workers
  std::vector<std::unique_ptr<ControlWorker>> realtime_;
  std::unique_ptr<ControlWorker> fast_;
};

}  // namespace bead::engine
