#pragma once

#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>

namespace bead::engine {

class ControlWorker;

// The realtime control workers of one SessionRunner, on one grid of periods: period k is due
// to start at epoch + k * period for all of them, so that a worker can tell how far a peer has
// got and tick the sessions of a peer that is late for a period (cover): each session still
// has one owner, and any worker of the group may tick it when that owner has not by the middle
// of the period. On a virtual machine the host stalls one vCPU at a time far more often than
// both (docs/benchmarks.md): a stalled worker's sessions are then ticked on the other core.
//
// Workers join on construction (one thread constructs them all) up to `capacity`; a worker that
// has joined may be read by the others' threads until every worker of the group has stopped, so
// all of them are stopped before any is destroyed (stop_all: SessionRunner's destructor, or the
// first worker's).
class WorkerGroup {
 public:
  WorkerGroup(std::size_t capacity, std::chrono::steady_clock::duration period)
      : epoch_(std::chrono::steady_clock::now()),
        period_(period),
        capacity_(capacity),
        workers_(std::make_unique<std::atomic<ControlWorker*>[]>(capacity)) {}

  static std::chrono::steady_clock::duration period_of(double rate_hz) {
    return std::chrono::duration_cast<std::chrono::steady_clock::duration>(
        std::chrono::duration<double>(1.0 / rate_hz));
  }

  // From the constructing thread, before the workers' threads read the group.
  // Its place in the group, nullopt when full.
  std::optional<std::size_t> join(ControlWorker* worker) {
    const std::size_t i = size_.load(std::memory_order_relaxed);
    if (i >= capacity_) return std::nullopt;
    workers_[i].store(worker, std::memory_order_relaxed);
    size_.store(i + 1, std::memory_order_release);
    return i;
  }
  // The last to join leaves again (its thread could not start). Constructing thread only.
  void withdraw(const ControlWorker* worker) {
    const std::size_t n = size_.load(std::memory_order_relaxed);
    if (n > 0 && workers_[n - 1].load(std::memory_order_relaxed) == worker)
      size_.store(n - 1, std::memory_order_release);
  }
  // Stops every worker (ControlWorker::stop), once: before any of them is destroyed, since each
  // reads the others. SessionRunner's destructor and the first ~ControlWorker of the group call
  // it, from the thread that destroys the workers.
  void stop_all();
  std::size_t size() const { return size_.load(std::memory_order_acquire); }
  ControlWorker* worker(std::size_t i) const { return workers_[i].load(std::memory_order_relaxed); }

  std::chrono::steady_clock::time_point start_of(std::int64_t k) const {
    return epoch_ + k * period_;
  }
  // The period under way at `t` (its start at or before t).
  std::int64_t period_at(std::chrono::steady_clock::time_point t) const {
    return (t - epoch_) / period_;
  }
  std::chrono::steady_clock::duration period() const { return period_; }

 private:
  std::chrono::steady_clock::time_point epoch_;
  std::chrono::steady_clock::duration period_;
  std::size_t capacity_;
  std::unique_ptr<std::atomic<ControlWorker*>[]> workers_;
  std::atomic<std::size_t> size_{0};
  bool all_stopped_ = false;  // the destroying thread's only
};

}  // namespace bead::engine
