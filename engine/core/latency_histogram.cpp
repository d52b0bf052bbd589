#include "engine/core/latency_histogram.hpp"

#include <algorithm>

namespace bead::engine {

const std::array<std::int64_t, LatencyHistogram::kBounds>& LatencyHistogram::bounds_ns() {
  static const auto bounds = [] {
    // Tenths of the decade: 1, 1.2, 1.5, 2, 2.5, 3, 4, 5, 6, 7, 8.
    constexpr std::array<std::int64_t, 11> kTenths = {10, 12, 15, 20, 25, 30, 40, 50, 60, 70, 80};
    std::array<std::int64_t, kBounds> b{};
    std::size_t i = 0;
    std::int64_t decade = 100;  // 1 us = 10 tenths of 100 ns
    for (int d = 0; d < 7; ++d, decade *= 10)
      for (const auto t : kTenths) b[i++] = t * decade;
    b[i] = 10 * decade;  // 10 s
    return b;
  }();
  return bounds;
}

std::size_t LatencyHistogram::bucket_of(std::int64_t ns) {
  const auto& b = bounds_ns();
  return static_cast<std::size_t>(std::lower_bound(b.begin(), b.end(), ns) - b.begin());
}

LatencyHistogram::Snapshot LatencyHistogram::snapshot() const {
  Snapshot s;
  for (std::size_t i = 0; i < kBuckets; ++i)
    s.counts[i] = counts_[i].load(std::memory_order_relaxed);
  s.count = count_.load(std::memory_order_relaxed);
  s.sum_ns = sum_ns_.load(std::memory_order_relaxed);
  s.max_ns = max_ns_.load(std::memory_order_relaxed);
  return s;
}

std::int64_t LatencyHistogram::Snapshot::quantile_ns(double q) const {
  std::uint64_t total = 0;
  for (const auto c : counts) total += c;
  if (total == 0) return 0;
  const double rank = std::clamp(q, 0.0, 1.0) * static_cast<double>(total);
  std::uint64_t seen = 0;
  for (std::size_t i = 0; i < kBuckets; ++i) {
    seen += counts[i];
    if (static_cast<double>(seen) >= rank && seen > 0)
      return i < kBounds ? std::min(bounds_ns()[i], max_ns) : max_ns;
  }
  return max_ns;
}

std::uint64_t LatencyHistogram::Snapshot::count_at_or_below(std::int64_t bound_ns) const {
  const auto& b = bounds_ns();
  const auto end =
      static_cast<std::size_t>(std::upper_bound(b.begin(), b.end(), bound_ns) - b.begin());
  std::uint64_t n = 0;
  for (std::size_t i = 0; i < end; ++i) n += counts[i];
  return n;
}

void LatencyHistogram::Snapshot::add(const Snapshot& other) {
  for (std::size_t i = 0; i < kBuckets; ++i) counts[i] += other.counts[i];
  count += other.count;
  sum_ns += other.sum_ns;
  max_ns = std::max(max_ns, other.max_ns);
}

}  // namespace bead::engine
