#include "engine/core/latency_histogram.hpp"

#include <gtest/gtest.h>

#include <algorithm>

#include "allocation_counter.hpp"

namespace bead::engine {
namespace {

TEST(LatencyHistogram, BoundsRunFromOneMicrosecondToTenSecondsInNiceSteps) {
  const auto& b = LatencyHistogram::bounds_ns();
  EXPECT_EQ(b.front(), 1'000);
  EXPECT_EQ(b.back(), 10'000'000'000);
  EXPECT_TRUE(std::is_sorted(b.begin(), b.end()));
  EXPECT_EQ(std::adjacent_find(b.begin(), b.end()), b.end());
  // Every 1-2.5-5 step is a bound, and neighbours are at most a third apart.
  for (const std::int64_t v : {5'000LL, 25'000LL, 100'000LL, 2'500'000LL, 1'000'000'000LL})
    EXPECT_TRUE(std::binary_search(b.begin(), b.end(), v)) << v;
  for (std::size_t i = 1; i < b.size(); ++i)
    EXPECT_LE(static_cast<double>(b[i]), 4.0 / 3.0 * static_cast<double>(b[i - 1]) + 1e-9) << i;
}

TEST(LatencyHistogram, CountsEachValueInTheFirstBucketAtOrAboveIt) {
  EXPECT_EQ(LatencyHistogram::bucket_of(0), 0u);
  EXPECT_EQ(LatencyHistogram::bucket_of(1'000), 0u);
  EXPECT_EQ(LatencyHistogram::bucket_of(1'001), 1u);  // (1 us, 1.2 us]
  EXPECT_EQ(LatencyHistogram::bucket_of(10'000'000'000), LatencyHistogram::kBounds - 1);
  EXPECT_EQ(LatencyHistogram::bucket_of(10'000'000'001), LatencyHistogram::kBounds);
}

TEST(LatencyHistogram, QuantilesAreTheUpperBoundOfTheirBucketCappedAtTheMaximum) {
  LatencyHistogram h;
  for (int i = 0; i < 98; ++i) h.record(40'000);  // 40 us
  h.record(900'000);                              // 0.9 ms
  h.record(3'100'000);                            // 3.1 ms
  const auto s = h.snapshot();
  EXPECT_EQ(s.count, 100u);
  EXPECT_EQ(s.max_ns, 3'100'000);
  EXPECT_EQ(s.sum_ns, 98u * 40'000 + 900'000 + 3'100'000);
  EXPECT_EQ(s.quantile_ns(0.5), 40'000);
  EXPECT_EQ(s.quantile_ns(0.98), 40'000);
  EXPECT_EQ(s.quantile_ns(0.99), 1'000'000);  // the bucket (0.8 ms, 1 ms]
  EXPECT_EQ(s.quantile_ns(1.0), 3'100'000);   // (3 ms, 4 ms], capped at the maximum
  EXPECT_EQ(s.count_at_or_below(50'000), 98u);
  EXPECT_EQ(s.count_at_or_below(1'000'000), 99u);
  EXPECT_EQ(LatencyHistogram::Snapshot{}.quantile_ns(0.99), 0);
}

TEST(LatencyHistogram, NegativeValuesCountAsZeroAndHugeOnesInTheLastBucket) {
  LatencyHistogram h;
  h.record(-5);
  h.record(50'000'000'000);
  const auto s = h.snapshot();
  EXPECT_EQ(s.counts.front(), 1u);
  EXPECT_EQ(s.counts.back(), 1u);
  EXPECT_EQ(s.quantile_ns(1.0), 50'000'000'000);
}

TEST(LatencyHistogram, SnapshotsAdd) {
  LatencyHistogram a;
  LatencyHistogram b;
  a.record(2'000);
  b.record(7'000'000);
  auto s = a.snapshot();
  s.add(b.snapshot());
  EXPECT_EQ(s.count, 2u);
  EXPECT_EQ(s.max_ns, 7'000'000);
  EXPECT_EQ(s.count_at_or_below(2'000), 1u);
}

TEST(LatencyHistogram, RecordingAllocatesNothing) {
  LatencyHistogram h;
  bead::testing::ScopedAllocationCount allocations;
  for (int i = 0; i < 1000; ++i) h.record(i * 997);
  EXPECT_EQ(allocations.count(), 0);
}

}  // namespace
}  // namespace bead::engine
