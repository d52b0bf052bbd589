#include "engine/trajectory/sample_times.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>
#include <limits>
#include <string>

namespace bead::engine {
namespace {

SampleTimes make_ok(double duration_s, double rate_hz) {
  auto times = SampleTimes::make(duration_s, rate_hz, "rate_hz");
  EXPECT_TRUE(times.ok()) << duration_s << " s at " << rate_hz
                          << " Hz: " << (times.ok() ? "" : times.error().message);
  return times.ok() ? *times : *SampleTimes::make(1.0, 1.0, "rate_hz");
}

TEST(SampleTimes, BothEndsAreAlwaysSampled) {
  for (double d : {0.001, 0.3, 1.0, 1.05, 2.5, 7.123}) {
    for (double rate : {1.0, 3.0, 10.0, 100.0, 1000.0}) {
      const SampleTimes times = make_ok(d, rate);
      ASSERT_GE(times.size(), 2u) << d << " s at " << rate << " Hz";
      EXPECT_EQ(times[0], 0.0) << d << " s at " << rate << " Hz";
      EXPECT_EQ(times[times.size() - 1], d) << d << " s at " << rate << " Hz";
    }
  }
}

TEST(SampleTimes, GridIsIOverRate) {
  const SampleTimes times = make_ok(2.5, 40.0);
  ASSERT_EQ(times.size(), 101u);
  for (std::size_t i = 0; i + 1 < times.size(); ++i) {
    EXPECT_EQ(times[i], static_cast<double>(i) / 40.0) << "i " << i;
  }
}

TEST(SampleTimes, EndIsAppendedWhenTheGridMissesIt) {
  // 1.05 s at 10 Hz: the grid 0, 0.1, ..., 1.0 (11 samples) and then the end, 1.05.
  const SampleTimes times = make_ok(1.05, 10.0);
  ASSERT_EQ(times.size(), 12u);
  for (std::size_t i = 0; i <= 10; ++i) EXPECT_EQ(times[i], static_cast<double>(i) / 10.0);
  EXPECT_EQ(times[11], 1.05);
  EXPECT_LT(times[10], times[11]);

  // Just past a grid point still gets its own end sample.
  const SampleTimes past = make_ok(1.0000001, 10.0);
  ASSERT_EQ(past.size(), 12u);
  EXPECT_EQ(past[10], 1.0);
  EXPECT_EQ(past[11], 1.0000001);

  // Shorter than one interval: just the two ends.
  const SampleTimes short_one = make_ok(0.004, 100.0);
  ASSERT_EQ(short_one.size(), 2u);
  EXPECT_EQ(short_one[0], 0.0);
  EXPECT_EQ(short_one[1], 0.004);
}

TEST(SampleTimes, EndOnTheGridIsNotDuplicated) {
  const SampleTimes one = make_ok(1.0, 100.0);
  ASSERT_EQ(one.size(), 101u);
  EXPECT_EQ(one[99], 0.99);
  EXPECT_EQ(one[100], 1.0);

  EXPECT_EQ(make_ok(2.0, 50.0).size(), 101u);
  EXPECT_EQ(make_ok(10.0, 1.0).size(), 11u);
  // duration * rate off a whole number only by rounding (0.3 * 10 = 3.0000000000000004,
  // 0.29 * 100 = 28.999999999999996): still on the grid.
  const SampleTimes a = make_ok(0.3, 10.0);
  ASSERT_EQ(a.size(), 4u);
  EXPECT_EQ(a[3], 0.3);
  const SampleTimes b = make_ok(0.29, 100.0);
  ASSERT_EQ(b.size(), 30u);
  EXPECT_EQ(b[29], 0.29);
  for (std::size_t i = 1; i < b.size(); ++i) EXPECT_LT(b[i - 1], b[i]) << "i " << i;
}

TEST(SampleTimes, RateMustBeAPositiveFiniteNumber) {
  for (double rate :
       {0.0, -0.0, -1.0, -100.0, std::numeric_limits<double>::quiet_NaN(),
        std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()}) {
    auto times = SampleTimes::make(1.0, rate, "spec.rate_hz");
    ASSERT_FALSE(times.ok()) << "rate " << rate;
    EXPECT_EQ(times.error().field, "spec.rate_hz") << "rate " << rate;
    EXPECT_EQ(times.error().code, "invalid_field");
    EXPECT_EQ(times.error().message.rfind("spec.rate_hz", 0), 0u) << times.error().message;
    EXPECT_NE(times.error().message.find("positive"), std::string::npos) << times.error().message;
  }
  auto cli = SampleTimes::make(1.0, -5.0, "--rate");
  ASSERT_FALSE(cli.ok());
  EXPECT_EQ(cli.error().field, "--rate");
  EXPECT_NE(cli.error().message.find("--rate"), std::string::npos);
  EXPECT_NE(cli.error().message.find("-5"), std::string::npos) << cli.error().message;
}

TEST(SampleTimes, TenMillionSamplesIsTheLimit) {
  EXPECT_EQ(SampleTimes::kMaxSamples, 10'000'000u);
  // 9999.999 s at 1 kHz: 9,999,999 intervals, exactly 10,000,000 samples.
  auto at_limit = SampleTimes::make(9999.999, 1000.0, "rate_hz");
  ASSERT_TRUE(at_limit.ok()) << at_limit.error().message;
  EXPECT_EQ(at_limit->size(), 10'000'000u);
  EXPECT_EQ((*at_limit)[at_limit->size() - 1], 9999.999);

  // 10000 s at 1 kHz: one sample more.
  auto over = SampleTimes::make(10000.0, 1000.0, "rate_hz");
  ASSERT_FALSE(over.ok());
  EXPECT_EQ(over.error().field, "rate_hz");
  EXPECT_EQ(over.error().code, "invalid_field");
  const std::string& m = over.error().message;
  EXPECT_EQ(m.rfind("rate_hz", 0), 0u) << m;
  EXPECT_NE(m.find("10000001"), std::string::npos) << m;
  EXPECT_NE(m.find("10000000"), std::string::npos) << m;

  // A count too large for any size_t is refused too, not wrapped.
  auto huge = SampleTimes::make(3600.0, 1e300, "rate_hz");
  ASSERT_FALSE(huge.ok());
  EXPECT_EQ(huge.error().field, "rate_hz");
}

TEST(SampleTimes, CustomLimitIsHonoured) {
  auto over = SampleTimes::make(1.0, 100.0, "rate_hz", 100);  // 101 samples
  ASSERT_FALSE(over.ok());
  EXPECT_EQ(over.error().field, "rate_hz");
  // The count (101) and, after it, the limit (100); "100 Hz" before the count does not count.
  const std::string& m = over.error().message;
  const auto count_at = m.find("101");
  ASSERT_NE(count_at, std::string::npos) << m;
  EXPECT_NE(m.find("100", count_at + 3), std::string::npos) << m;

  auto at = SampleTimes::make(1.0, 99.0, "rate_hz", 100);  // 100 samples
  ASSERT_TRUE(at.ok()) << at.error().message;
  EXPECT_EQ(at->size(), 100u);

  // The appended end counts: 1.05 s at 10 Hz is 12 samples.
  EXPECT_FALSE(SampleTimes::make(1.05, 10.0, "rate_hz", 11).ok());
  EXPECT_TRUE(SampleTimes::make(1.05, 10.0, "rate_hz", 12).ok());
}

}  // namespace
}  // namespace bead::engine
