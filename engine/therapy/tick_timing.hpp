#pragma once

#include <atomic>
#include <cstdint>

#include "engine/core/latency_histogram.hpp"

namespace bead::engine {

// How the ticks of one session (or of one control worker) kept time: for each tick, its
// lateness (when it started, after the time its period was due to start) and its duration, and
// whether it missed its deadline (ended after its period was over). One writer at a time, with
// relaxed atomic stores only (a worker's: its thread; a session's: whoever holds its
// PeriodClaim, which orders one writer's stores before the next's); any thread may read.
class TickTiming {
 public:
  struct Snapshot {
    std::uint64_t ticks = 0;
    std::uint64_t deadline_misses = 0;
    LatencyHistogram::Snapshot lateness;
    LatencyHistogram::Snapshot duration;
    void add(const Snapshot& other) {
      ticks += other.ticks;
      deadline_misses += other.deadline_misses;
      lateness.add(other.lateness);
      duration.add(other.duration);
    }
  };

  // A realtime tick. Writer thread only.
  void record(std::int64_t lateness_ns, std::int64_t duration_ns, bool missed) {
    bump(ticks_);
    if (missed) bump(misses_);
    lateness_.record(lateness_ns);
    duration_.record(duration_ns);
  }
  // A tick without a clock to keep (fast pacing): its duration only.
  void record_unpaced(std::int64_t duration_ns) {
    bump(ticks_);
    duration_.record(duration_ns);
  }

  // Periods a stalled worker skipped (no tick ran in them): each a deadline miss.
  void add_missed_periods(std::uint64_t n) {
    misses_.store(misses_.load(std::memory_order_relaxed) + n, std::memory_order_relaxed);
  }

  std::uint64_t ticks() const { return ticks_.load(std::memory_order_relaxed); }
  std::uint64_t deadline_misses() const { return misses_.load(std::memory_order_relaxed); }
  Snapshot snapshot() const {
    return Snapshot{ticks(), deadline_misses(), lateness_.snapshot(), duration_.snapshot()};
  }

 private:
  static void bump(std::atomic<std::uint64_t>& a) {
    a.store(a.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
  }
  std::atomic<std::uint64_t> ticks_{0};
  std::atomic<std::uint64_t> misses_{0};
  LatencyHistogram lateness_;
  LatencyHistogram duration_;
};

}  // namespace bead::engine
