#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "engine/core/latency_histogram.hpp"
#include "engine/therapy/session.hpp"

namespace bead::engine {

struct ControlWorkerConfig {
  Pacing pacing = Pacing::realtime;
  double rate_hz = 1000.0;
  std::size_t max_sessions = 512;
  // SCHED_FIFO priority for realtime workers (0: leave the thread's policy alone). Taken only
  // where the process may (root or CAP_SYS_NICE); see realtime_priority().
  int realtime_priority = 50;
  // Realtime: sleep until this long before each period's start, then spin (read the clock)
  // until it. The sleep's wake-up on this VM is late by more than a period about 1% of the time
  // (docs/benchmarks.md); spinning trades CPU time for punctual ticks. 0: sleep to the start.
  int spin_us = 0;
};

// The order in which a worker ticks `owned` in one period: the sessions with a stop or e-stop
// pending first, then the others, each group in the order of `owned`. Fills `order`, with
// `rest` as scratch (both cleared first; reserve them to keep the tick free of allocation).
void tick_order(const std::vector<std::shared_ptr<Session>>& owned, std::vector<Session*>& order,
                std::vector<Session*>& rest);

// One control thread stepping every session it owns once per period. Realtime pacing keeps
// absolute deadlines on steady_clock: period k is due to start at S + k * period and each of
// its ticks must end by S + (k + 1) * period. Every tick's lateness (its start after the
// period's due start) and duration are recorded in the session's TickTiming and the worker's,
// and a tick that ends after its deadline is a deadline miss of its session. A worker that has
// fallen behind ticks on without sleeping until it has caught up; more than 20 periods behind
// (the machine stalled), it skips the periods in between, each a miss for every session. Fast
// pacing never sleeps and records durations only. Sessions with a stop or e-stop pending are
// ticked first in their period, so that the robot's stop does not wait for the others' ticks.
// Sessions arrive through an inbox that the loop only try_locks between periods, so a caller of
// add() can never delay a tick.
class ControlWorker {
 public:
  explicit ControlWorker(ControlWorkerConfig config);
  ~ControlWorker();
  ControlWorker(const ControlWorker&) = delete;
  ControlWorker& operator=(const ControlWorker&) = delete;

  void add(std::shared_ptr<Session> session);
  std::size_t load() const { return load_.load(std::memory_order_relaxed); }
  std::uint64_t periods() const { return periods_.load(std::memory_order_relaxed); }
  // Over every session this worker has ticked (sessions that have left included).
  std::uint64_t deadline_misses() const { return timing_.deadline_misses(); }
  const TickTiming& timing() const { return timing_; }
  // How late the worker woke for each realtime period: its first tick's lateness. Apart from
  // timing(), whose lateness also holds each session's wait for the ticks before its own.
  LatencyHistogram::Snapshot wake_lateness() const { return wake_lateness_.snapshot(); }
  Pacing pacing() const { return config_.pacing; }
  // True once the thread runs with SCHED_FIFO.
  bool realtime_priority() const { return realtime_priority_.load(); }

 private:
  void run();
  bool adopt();  // true when sessions were attached
  void make_realtime();
  void tick_owned(std::chrono::steady_clock::time_point due_start,
                  std::chrono::steady_clock::duration period);
  void tick_one(Session& session, std::chrono::steady_clock::time_point due_start,
                std::chrono::steady_clock::time_point deadline,
                std::chrono::steady_clock::time_point& t);
  void wait_until(std::chrono::steady_clock::time_point when) const;

  ControlWorkerConfig config_;
  std::vector<std::shared_ptr<Session>> owned_;  // touched by the worker thread only
  std::mutex inbox_mutex_;
  std::condition_variable inbox_ready_;
  std::vector<std::shared_ptr<Session>> inbox_;
  std::vector<std::shared_ptr<Session>> adopting_;  // worker thread only
  std::atomic<std::size_t> load_{0};
  std::atomic<std::uint64_t> periods_{0};
  TickTiming timing_;               // written by the worker thread only
  LatencyHistogram wake_lateness_;  // written by the worker thread only
  std::vector<Session*> order_;     // worker thread only: this period's ticks, in order
  std::vector<Session*> rest_;      // worker thread only: scratch of tick_order
  std::atomic<bool> stopping_{false};
  std::atomic<bool> realtime_priority_{false};
  std::thread thread_;
};

}  // namespace bead::engine
