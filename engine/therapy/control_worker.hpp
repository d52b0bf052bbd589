#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "engine/therapy/session.hpp"

namespace bead::engine {

struct ControlWorkerConfig {
  Pacing pacing = Pacing::realtime;
  double rate_hz = 1000.0;
  std::size_t max_sessions = 512;
  // SCHED_FIFO priority for realtime workers (0: leave the thread's policy alone). Taken only
  // where the process may (root or CAP_SYS_NICE); see realtime_priority().
  int realtime_priority = 50;
};

// One control thread stepping every session it owns once per period. Realtime pacing keeps
// absolute deadlines on steady_clock and counts a miss for each session whenever a period's
// ticks end after its deadline; fast pacing never sleeps. Sessions arrive through an inbox that
// the loop only try_locks between periods, so a caller of add() can never delay a tick.
class ControlWorker {
 public:
  explicit ControlWorker(ControlWorkerConfig config);
  ~ControlWorker();
  ControlWorker(const ControlWorker&) = delete;
  ControlWorker& operator=(const ControlWorker&) = delete;

  void add(std::shared_ptr<Session> session);
  std::size_t load() const { return load_.load(std::memory_order_relaxed); }
  std::uint64_t periods() const { return periods_.load(std::memory_order_relaxed); }
  std::uint64_t deadline_misses() const { return misses_.load(std::memory_order_relaxed); }
  Pacing pacing() const { return config_.pacing; }
  // True once the thread runs with SCHED_FIFO.
  bool realtime_priority() const { return realtime_priority_.load(); }

 private:
  void run();
  bool adopt();  // true when sessions were attached
  void make_realtime();

  ControlWorkerConfig config_;
  std::vector<std::shared_ptr<Session>> owned_;  // touched by the worker thread only
  std::mutex inbox_mutex_;
  std::condition_variable inbox_ready_;
  std::vector<std::shared_ptr<Session>> inbox_;
  std::vector<std::shared_ptr<Session>> adopting_;  // worker thread only
  std::atomic<std::size_t> load_{0};
  std::atomic<std::uint64_t> periods_{0};
  std::atomic<std::uint64_t> misses_{0};
  std::atomic<bool> stopping_{false};
  std::atomic<bool> realtime_priority_{false};
  std::thread thread_;
};

}  // namespace bead::engine
