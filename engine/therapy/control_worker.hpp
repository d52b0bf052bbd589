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
#include "engine/therapy/worker_group.hpp"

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
  // Realtime, in a WorkerGroup: a peer that has not finished a period by this fraction of it has
  // its sessions ticked by this worker (after its own); 1 or more: never.
  double cover_at = 0.5;
};

// The order in which a worker ticks `owned` in one period: the sessions with a stop or e-stop
// pending first, then the others, each group in the order of `owned`. Fills `order`, with
// `rest` as scratch (both cleared first; reserve them to keep the tick free of allocation).
void tick_order(const std::vector<std::shared_ptr<Session>>& owned, std::vector<Session*>& order,
                std::vector<Session*>& rest);

// One control thread stepping every session it owns once per period. Realtime pacing keeps
// absolute deadlines on steady_clock: period k is due to start at S + k * period (S: the
// group's epoch) and each of its ticks must end by S + (k + 1) * period. Every tick's lateness
// (its start after the period's due start) and duration are recorded in the session's
// TickTiming and the worker's, and a tick that ends after its deadline is a deadline miss of
// its session. A worker that has fallen behind ticks on without sleeping until it has caught
// up; more than 20 periods behind (the machine stalled), it skips to the current period, and
// each period a session was not ticked in is a miss of that session. Sessions with a stop or
// e-stop pending are ticked first in their period, so that the robot's stop does not wait for
// the others' ticks. In a WorkerGroup, a worker that is on time and has ticked its own sessions
// ticks those of a peer that has not finished the period by config.cover_at of it (each
// session's PeriodClaim keeps it to one tick per period). Sessions arrive through an inbox that
// the loop only try_locks between periods, so a caller of add() can never delay a tick.
class ControlWorker {
 public:
  // `group`: realtime workers that cover for each other (nullptr: on its own). It must outlive
  // the worker.
  explicit ControlWorker(ControlWorkerConfig config, WorkerGroup* group = nullptr);
  ~ControlWorker();  // stops every worker of its group (see WorkerGroup::stop_all)
  // Ends the thread. Idempotent. In a group, the peers go on ticking this worker's sessions
  // until they stop too; every worker of a group is stopped before any of them is destroyed.
  void stop();
  ControlWorker(const ControlWorker&) = delete;
  ControlWorker& operator=(const ControlWorker&) = delete;

  void add(std::shared_ptr<Session> session);
  std::size_t load() const { return load_.load(std::memory_order_relaxed); }
  std::uint64_t periods() const { return periods_.load(std::memory_order_relaxed); }
  // Over every session this worker has ticked (sessions that have left included).
  std::uint64_t deadline_misses() const { return timing_.deadline_misses(); }
  const TickTiming& timing() const { return timing_; }
  // How late the worker woke for each realtime period it slept until (not the periods it ran at
  // once, behind). Apart from timing(), whose lateness also holds each session's wait for the
  // ticks before its own.
  LatencyHistogram::Snapshot wake_lateness() const { return wake_lateness_.snapshot(); }
  // Ticks of a peer's sessions that this worker ran because the peer was late (in timing() too).
  std::uint64_t covered_ticks() const { return covered_ticks_.load(std::memory_order_relaxed); }
  Pacing pacing() const { return config_.pacing; }
  // The worker's thread (the tests stall it with a signal, as a host stalls a vCPU).
  std::thread::native_handle_type native_handle() { return thread_.native_handle(); }
  // True once the thread runs with SCHED_FIFO.
  bool realtime_priority() const { return realtime_priority_.load(); }

 private:
  void run();
  void run_fast();
  void adopt();
  void make_realtime();
  void tick_period(std::int64_t k, bool woke);
  // Ticks `session` for each period after its last, through k, when its claim is free.
  // Returns how many ticks ran (0 when another worker holds the claim, or it is done already).
  // No tick starts at or after `until`.
  int tick_through(Session& session, std::int64_t k, std::chrono::steady_clock::time_point& t,
                   std::chrono::steady_clock::time_point until);
  void tick_one(Session& session, std::int64_t p, std::chrono::steady_clock::time_point& t);
  bool peers_have_sessions() const;
  void cover_peers(std::int64_t k);
  void cover(ControlWorker& peer, std::int64_t k, std::chrono::steady_clock::time_point period_end);
  void drop_finished();
  void wait_until(std::chrono::steady_clock::time_point when) const;

  ControlWorkerConfig config_;
  std::unique_ptr<WorkerGroup> own_group_;  // when not given one
  WorkerGroup* group_;
  // Changed by the worker thread only, holding roster_busy_; read by it and by a covering peer
  // holding roster_busy_. Both only try to take it: neither ever waits.
  std::vector<std::shared_ptr<Session>> owned_;
  std::atomic<bool> roster_busy_{false};
  std::atomic<std::int64_t> done_period_{-1};  // the last period this worker's ticks finished
  std::atomic<std::uint64_t> covered_ticks_{0};
  std::mutex inbox_mutex_;
  std::condition_variable inbox_ready_;
  std::vector<std::shared_ptr<Session>> inbox_;
  std::vector<std::shared_ptr<Session>> adopting_;  // worker thread only
  std::atomic<std::size_t> load_{0};
  std::atomic<std::uint64_t> periods_{0};
  TickTiming timing_;                  // written by the worker thread only
  LatencyHistogram wake_lateness_;     // written by the worker thread only
  std::vector<Session*> order_;        // worker thread only: this period's ticks, in order
  std::vector<Session*> rest_;         // worker thread only: scratch of tick_order
  std::vector<Session*> cover_order_;  // worker thread only: a peer's sessions, in order
  std::vector<Session*> cover_rest_;
  std::atomic<bool> stopping_{false};
  std::atomic<bool> realtime_priority_{false};
  std::thread thread_;
};

}  // namespace bead::engine
