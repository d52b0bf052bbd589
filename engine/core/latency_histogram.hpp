#pragma once

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>

namespace bead::engine {

// A histogram of durations (ns) for one writer thread and any number of readers, made for the
// control tick: record() is a handful of relaxed atomic loads and stores (no read-modify-write,
// no lock, no allocation), so it costs a few ns and never waits. Readers take a snapshot()
// whose buckets may be a record or two apart from each other while the writer runs.
//
// Buckets are "nice" upper bounds (le) from 1 us to 10 s, 11 per decade (1, 1.2, 1.5, 2, 2.5,
// 3, 4, 5, 6, 7, 8 x 10^k ns), plus one for anything longer: a quantile read from them is at
// most a third above the true value (the maximum is kept exactly). /metrics exports every
// bucket.
class LatencyHistogram {
 public:
  static constexpr std::size_t kBounds = 7 * 11 + 1;    // 1 us .. 10 s
  static constexpr std::size_t kBuckets = kBounds + 1;  // the last: above 10 s
  static const std::array<std::int64_t, kBounds>& bounds_ns();

  struct Snapshot {
    std::array<std::uint64_t, kBuckets> counts{};
    std::uint64_t count = 0;
    std::uint64_t sum_ns = 0;
    std::int64_t max_ns = 0;

    // The upper bound of the bucket holding the q-th quantile (0 < q <= 1), at most max_ns;
    // 0 when empty.
    std::int64_t quantile_ns(double q) const;
    // Samples at or below `bound_ns`, which must be one of bounds_ns() (else the bucket below).
    std::uint64_t count_at_or_below(std::int64_t bound_ns) const;
    void add(const Snapshot& other);
  };

  // Writer thread only. Negative values count as 0.
  void record(std::int64_t ns) {
    if (ns < 0) ns = 0;
    bump(counts_[bucket_of(ns)], 1);
    bump(count_, 1);
    bump(sum_ns_, static_cast<std::uint64_t>(ns));
    if (ns > max_ns_.load(std::memory_order_relaxed)) max_ns_.store(ns, std::memory_order_relaxed);
  }
  Snapshot snapshot() const;
  static std::size_t bucket_of(std::int64_t ns);

 private:
  static void bump(std::atomic<std::uint64_t>& a, std::uint64_t by) {
    a.store(a.load(std::memory_order_relaxed) + by, std::memory_order_relaxed);
  }
  std::array<std::atomic<std::uint64_t>, kBuckets> counts_{};
  std::atomic<std::uint64_t> count_{0};
  std::atomic<std::uint64_t> sum_ns_{0};
  std::atomic<std::int64_t> max_ns_{0};
};

}  // namespace bead::engine
