#include "db/telemetry_codec.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>

#include "tests/unit/db/test_support.hpp"

namespace bead::db {
namespace {

using engine::Sample;
using engine::SessionState;
using testing::make_sample;
using testing::same_sample;

std::uint64_t bits(double v) {
  return std::bit_cast<std::uint64_t>(v);
}

bool bitwise_equal(const Sample& a, const Sample& b) {
  auto vec = [](const Eigen::Vector3d& x, const Eigen::Vector3d& y) {
    return bits(x.x()) == bits(y.x()) && bits(x.y()) == bits(y.y()) && bits(x.z()) == bits(y.z());
  };
  return bits(a.t_s) == bits(b.t_s) && vec(a.hand_position, b.hand_position) &&
         vec(a.hand_velocity, b.hand_velocity) && vec(a.interaction_force, b.interaction_force) &&
         vec(a.bead_position, b.bead_position) && vec(a.command_force, b.command_force) &&
         a.trial_index == b.trial_index && a.state == b.state && a.safety_flags == b.safety_flags;
}

TEST(TelemetryCodec, RoundTripIsExact) {
  std::vector<Sample> samples;
  for (int k = 0; k < 1000; ++k) samples.push_back(make_sample(k));
  const auto blob = pack_samples(samples);
  EXPECT_EQ(blob[2], 2) << "writes version 2";
  EXPECT_LT(blob.size(), packed_size_v1(samples.size()));
  EXPECT_LE(blob.size(), max_packed_size_v2(samples.size()));

  auto back = unpack_samples(blob);
  ASSERT_TRUE(back.ok()) << back.error().message;
  ASSERT_EQ(back->size(), samples.size());
  for (std::size_t k = 0; k < samples.size(); ++k) {
    EXPECT_TRUE(bitwise_equal((*back)[k], samples[k])) << "sample " << k;
  }
}

TEST(TelemetryCodec, Version1RoundTripIsExact) {
  std::vector<Sample> samples;
  for (int k = 0; k < 1000; ++k) samples.push_back(make_sample(k));
  const auto blob = pack_samples(samples, TelemetryLayout::v1);
  EXPECT_EQ(blob.size(), packed_size_v1(samples.size()));
  EXPECT_EQ(blob.size(), 8u + 134u * 1000u);

  auto back = unpack_samples(blob);
  ASSERT_TRUE(back.ok()) << back.error().message;
  ASSERT_EQ(back->size(), samples.size());
  for (std::size_t k = 0; k < samples.size(); ++k) {
    EXPECT_TRUE(bitwise_equal((*back)[k], samples[k])) << "sample " << k;
  }
}

TEST(TelemetryCodec, RoundTripKeepsSpecialValuesBitForBit) {
  Sample s;
  s.t_s = -0.0;
  s.hand_position = {std::numeric_limits<double>::quiet_NaN(),
                     std::numeric_limits<double>::infinity(),
                     -std::numeric_limits<double>::infinity()};
  s.hand_velocity = {std::numeric_limits<double>::denorm_min(), std::numeric_limits<double>::max(),
                     std::numeric_limits<double>::lowest()};
  s.interaction_force = {std::bit_cast<double>(std::uint64_t{0x7ff4000000000123}), 1e-300, -1e300};
  s.trial_index = std::numeric_limits<std::int32_t>::min();
  s.state = SessionState::interrupted;
  s.safety_flags = 0xff;
  Sample t = s;
  t.trial_index = std::numeric_limits<std::int32_t>::max();
  t.state = SessionState::created;
  t.safety_flags = 0;
  const std::vector<Sample> samples = {s, t};

  for (auto layout : {TelemetryLayout::v1, TelemetryLayout::v2}) {
    auto back = unpack_samples(pack_samples(samples, layout));
    ASSERT_TRUE(back.ok());
    ASSERT_EQ(back->size(), 2u);
    EXPECT_TRUE(bitwise_equal((*back)[0], s));
    EXPECT_TRUE(bitwise_equal((*back)[1], t));
  }
}

TEST(TelemetryCodec, Version1LayoutMatchesTheDocumentedBytes) {
  Sample s;
  s.t_s = 1.0;                         // 0x3FF0000000000000
  s.hand_position = {2.0, 0.0, 0.0};   // 0x4000000000000000
  s.command_force = {0.0, 0.0, -2.0};  // 0xC000000000000000
  s.trial_index = -2;                  // 0xFFFFFFFE
  s.state = SessionState::paused;      // 2
  s.safety_flags = 0x05;
  const std::vector<Sample> one = {s};
  const auto blob = pack_samples(one, TelemetryLayout::v1);
  ASSERT_EQ(blob.size(), 142u);
  // Header.
  EXPECT_EQ(blob[0], 0x42);
  EXPECT_EQ(blob[1], 0x54);
  EXPECT_EQ(blob[2], 1);
  EXPECT_EQ(blob[3], 0);
  EXPECT_EQ(blob[4], 1);
  EXPECT_EQ(blob[5], 0);
  EXPECT_EQ(blob[6], 0);
  EXPECT_EQ(blob[7], 0);
  const std::uint8_t* r = blob.data() + 8;
  // t_s, little-endian: the exponent byte last.
  EXPECT_EQ(r[6], 0xF0);
  EXPECT_EQ(r[7], 0x3F);
  // hand_position.x at 8.
  EXPECT_EQ(r[8 + 7], 0x40);
  // command_force.z at 104 + 16.
  EXPECT_EQ(r[120 + 7], 0xC0);
  // trial_index at 128.
  EXPECT_EQ(r[128], 0xFE);
  EXPECT_EQ(r[129], 0xFF);
  EXPECT_EQ(r[130], 0xFF);
  EXPECT_EQ(r[131], 0xFF);
  EXPECT_EQ(r[132], 2);
  EXPECT_EQ(r[133], 0x05);
}

TEST(TelemetryCodec, EmptyRunPacksToAHeader) {
  const auto blob = pack_samples(std::span<const Sample>{});
  EXPECT_EQ(blob.size(), kTelemetryV2HeaderBytes);
  auto count = packed_sample_count(blob);
  ASSERT_TRUE(count.ok());
  EXPECT_EQ(*count, 0u);
  const auto v1 = pack_samples(std::span<const Sample>{}, TelemetryLayout::v1);
  EXPECT_EQ(v1.size(), kTelemetryV1HeaderBytes);
  ASSERT_TRUE(packed_sample_count(v1).ok());
  EXPECT_EQ(*packed_sample_count(v1), 0u);
  auto back = unpack_samples(blob);
  ASSERT_TRUE(back.ok());
  EXPECT_TRUE(back->empty());
}

TEST(TelemetryCodec, PackReusesTheBuffer) {
  std::vector<Sample> samples = {make_sample(1), make_sample(2)};
  std::vector<std::uint8_t> buffer(10000, 0xAA);
  pack_samples(samples, buffer);
  EXPECT_LE(buffer.size(), max_packed_size_v2(2));
  EXPECT_EQ(buffer, pack_samples(samples));
  auto back = unpack_samples(buffer);
  ASSERT_TRUE(back.ok());
  EXPECT_TRUE(same_sample((*back)[1], samples[1]));
}

TEST(TelemetryCodec, ForEachVisitsInOrder) {
  std::vector<Sample> samples;
  for (int k = 0; k < 50; ++k) samples.push_back(make_sample(k));
  const auto blob = pack_samples(samples);
  std::vector<Sample> seen;
  auto status = for_each_packed_sample(blob, [&](const Sample& s) { seen.push_back(s); });
  ASSERT_TRUE(status.ok());
  ASSERT_EQ(seen.size(), samples.size());
  for (std::size_t k = 0; k < seen.size(); ++k) EXPECT_TRUE(same_sample(seen[k], samples[k]));
}

TEST(TelemetryCodec, RejectsDamagedVersion1Blocks) {
  std::vector<Sample> samples = {make_sample(0), make_sample(1), make_sample(2)};
  const auto good = pack_samples(samples, TelemetryLayout::v1);

  auto expect_corrupt = [](std::vector<std::uint8_t> blob, const std::string& what) {
    auto result = unpack_samples(blob);
    ASSERT_FALSE(result.ok()) << what;
    EXPECT_EQ(result.error().code, "telemetry_corrupt") << what;
    int visited = 0;
    auto status = for_each_packed_sample(blob, [&](const Sample&) { ++visited; });
    EXPECT_FALSE(status.ok()) << what;
    EXPECT_EQ(visited, 0) << what << ": nothing is delivered from a bad block";
  };

  expect_corrupt({}, "empty");
  expect_corrupt({0x42, 0x54, 1}, "short header");
  auto bad_magic = good;
  bad_magic[0] = 'X';
  expect_corrupt(bad_magic, "magic");
  auto newer = good;
  newer[2] = 3;
  expect_corrupt(newer, "version");
  auto truncated = good;
  truncated.pop_back();
  expect_corrupt(truncated, "truncated");
  auto longer = good;
  longer.push_back(0);
  expect_corrupt(longer, "trailing byte");
  auto wrong_count = good;
  wrong_count[4] = 4;
  expect_corrupt(wrong_count, "count");
  auto bad_state = good;
  bad_state[8 + 134 * 2 + 132] = 7;
  expect_corrupt(bad_state, "state");

  auto newer_result = unpack_samples(newer);
  EXPECT_NE(newer_result.error().message.find("version 3"), std::string::npos)
      << newer_result.error().message;
}

// ---- version 2 ----

std::vector<std::uint8_t> packed(const std::vector<Sample>& samples) {
  return pack_samples(samples, TelemetryLayout::v2);
}

void expect_round_trip(const std::vector<Sample>& samples, const std::string& what) {
  const auto blob = packed(samples);
  EXPECT_LE(blob.size(), max_packed_size_v2(samples.size())) << what;
  auto count = packed_sample_count(blob);
  ASSERT_TRUE(count.ok()) << what << ": " << count.error().message;
  EXPECT_EQ(*count, samples.size()) << what;
  auto back = unpack_samples(blob);
  ASSERT_TRUE(back.ok()) << what << ": " << back.error().message;
  ASSERT_EQ(back->size(), samples.size()) << what;
  for (std::size_t k = 0; k < samples.size(); ++k) {
    ASSERT_TRUE(bitwise_equal((*back)[k], samples[k])) << what << ", sample " << k;
  }
  std::size_t visited = 0;
  auto status = for_each_packed_sample(blob, [&](const Sample& s) {
    EXPECT_TRUE(bitwise_equal(s, samples[visited])) << what << ", visited sample " << visited;
    ++visited;
  });
  ASSERT_TRUE(status.ok()) << what;
  EXPECT_EQ(visited, samples.size()) << what;
}

std::uint64_t u64_at(const std::vector<std::uint8_t>& blob, std::size_t at) {
  std::uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v |= static_cast<std::uint64_t>(blob[at + i]) << (8 * i);
  return v;
}

std::uint32_t u32_at(const std::vector<std::uint8_t>& blob, std::size_t at) {
  return static_cast<std::uint32_t>(u64_at(blob, at) & 0xFFFFFFFFu);
}

void put_u32_at(std::vector<std::uint8_t>& blob, std::size_t at, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) blob[at + i] = static_cast<std::uint8_t>(v >> (8 * i));
}

void put_u64_at(std::vector<std::uint8_t>& blob, std::size_t at, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) blob[at + i] = static_cast<std::uint8_t>(v >> (8 * i));
}

TEST(TelemetryCodecV2, RecordedBlockIsExactAndSmaller) {
  // A block of a 1 kHz recording, t_s = k * (1.0 / 1000): the time grid predicts every t_s.
  std::vector<Sample> samples;
  for (int k = 5000; k < 5100; ++k) samples.push_back(make_sample(k));
  const auto blob = packed(samples);
  EXPECT_EQ(u64_at(blob, 12), 5000u) << "tick0";
  EXPECT_EQ(u64_at(blob, 20), bits(1.0 / 1000.0)) << "dt";
  const std::size_t control = kTelemetryV2HeaderBytes + kTelemetryV2RunBytes * u32_at(blob, 8);
  for (std::size_t k = 0; k < samples.size(); ++k) {
    EXPECT_EQ(blob[control + 8 * k] & 0x0F, 0) << "no t_s bytes for sample " << k;
  }
  EXPECT_LT(blob.size(), packed_size_v1(samples.size()) * 3 / 4);
  expect_round_trip(samples, "recorded");
}

TEST(TelemetryCodecV2, TimesOffTheGridAreExact) {
  std::vector<Sample> base;
  for (int k = 0; k < 64; ++k) base.push_back(make_sample(k));

  auto jittered = base;  // non-uniform: no grid
  for (std::size_t k = 0; k < jittered.size(); ++k) {
    jittered[k].t_s += 1e-7 * static_cast<double>((k * 7919) % 13);
  }
  expect_round_trip(jittered, "jittered");
  EXPECT_EQ(u64_at(packed(jittered), 20), 0u) << "dt 0: no grid";
  EXPECT_EQ(u64_at(packed(jittered), 12), 0u) << "tick0 0 without a grid";

  auto one_off = base;  // on the grid but for one sample and a gap
  one_off[17].t_s = std::nextafter(one_off[17].t_s, 1.0);
  for (std::size_t k = 40; k < one_off.size(); ++k) one_off[k].t_s += 2.5;
  expect_round_trip(one_off, "one off the grid, then a gap");
  EXPECT_NE(u64_at(packed(one_off), 20), 0u) << "the first samples still define a grid";

  auto backwards = base;
  std::reverse(backwards.begin(), backwards.end());
  expect_round_trip(backwards, "decreasing times");

  auto odd = base;
  odd[0].t_s = -0.0;
  odd[1].t_s = std::numeric_limits<double>::quiet_NaN();
  odd[2].t_s = -1.5;
  odd[3].t_s = std::numeric_limits<double>::infinity();
  odd[4].t_s = std::numeric_limits<double>::denorm_min();
  odd[5].t_s = std::bit_cast<double>(std::uint64_t{0xFFF0000000000001});  // a signalling NaN
  expect_round_trip(odd, "special times");

  auto negative_start = base;  // t0 < 0: no grid
  for (auto& s : negative_start) s.t_s -= 1.0;
  expect_round_trip(negative_start, "negative times");

  auto at_2500_hz = base;
  for (std::size_t k = 0; k < at_2500_hz.size(); ++k) {
    at_2500_hz[k].t_s = static_cast<double>(k + 123'456'789) * (1.0 / 2500.0);
  }
  const auto fast = packed(at_2500_hz);
  EXPECT_EQ(u64_at(fast, 20), bits(1.0 / 2500.0));
  EXPECT_EQ(u64_at(fast, 12), 123'456'789u);
  expect_round_trip(at_2500_hz, "2.5 kHz");

  std::vector<Sample> single = {make_sample(42)};
  expect_round_trip(single, "one sample");
}

TEST(TelemetryCodecV2, SpecialValuesAndEveryFieldChanging) {
  // Every sample its own run, every double of every sample different in all 64 bits: the
  // largest block.
  std::vector<Sample> samples;
  for (int k = 0; k < 50; ++k) {
    Sample s = make_sample(k);
    const double sign = k % 2 == 0 ? 1.0 : -1.0;
    s.hand_position = {sign * std::numeric_limits<double>::quiet_NaN(), -0.0 * sign,
                       sign * std::numeric_limits<double>::infinity()};
    s.hand_velocity = {std::numeric_limits<double>::denorm_min() * sign,
                       std::numeric_limits<double>::max() * sign,
                       std::numeric_limits<double>::lowest() * sign};
    s.interaction_force = {std::bit_cast<double>(std::uint64_t{0x7ff4000000000123} + k), sign,
                           -sign * 1e-300};
    s.bead_position = {0.0, -0.0, sign * 0.0};
    s.command_force = {std::bit_cast<double>(~std::uint64_t{0} - static_cast<std::uint64_t>(k)),
                       std::bit_cast<double>(static_cast<std::uint64_t>(k)), 1.0};
    s.trial_index = k % 3 == 0 ? std::numeric_limits<std::int32_t>::min() : -k;
    s.state = static_cast<SessionState>(k % 7);
    s.safety_flags = static_cast<std::uint8_t>(255 - k);
    samples.push_back(s);
  }
  expect_round_trip(samples, "special values");
  EXPECT_EQ(u32_at(packed(samples), 8), 50u) << "one run per sample";

  std::vector<Sample> alternating;  // every residual 8 bytes long
  for (int k = 0; k < 20; ++k) {
    Sample s;
    const std::uint64_t pattern = k % 2 == 0 ? 0x1000000000000000ULL : 0;
    s.t_s = std::bit_cast<double>(pattern);
    s.hand_position = Eigen::Vector3d::Constant(std::bit_cast<double>(pattern));
    s.hand_velocity = s.hand_position;
    s.interaction_force = s.hand_position;
    s.bead_position = s.hand_position;
    s.command_force = s.hand_position;
    alternating.push_back(s);
  }
  const auto blob = packed(alternating);
  // 20 samples, one run; the bits alternate 2^60 apart, so every difference from the
  // prediction is at least 2^60 (2^61 from sample 2 on): 8 bytes each.
  EXPECT_EQ(blob.size(), kTelemetryV2HeaderBytes + kTelemetryV2RunBytes + 8 * 20 + 8 * 16 * 20);
  expect_round_trip(alternating, "alternating bits");
}

TEST(TelemetryCodecV2, LayoutMatchesTheDocumentedBytes) {
  Sample s;
  s.t_s = 1.0;                         // on the grid tick0 = 2, dt = 0.5
  s.hand_position = {2.0, 0.0, 0.0};   // 0x4000000000000000
  s.command_force = {0.0, 0.0, -2.0};  // 0xC000000000000000
  s.trial_index = -2;                  // 0xFFFFFFFE
  s.state = SessionState::paused;      // 2
  s.safety_flags = 0x05;
  Sample t = s;
  t.t_s = 1.5;
  t.hand_position.x() = std::bit_cast<double>(std::uint64_t{0x4000000000000001});  // 1 more
  t.safety_flags = 0;                                                              // a new run
  const std::vector<Sample> two = {s, t};
  const auto blob = packed(two);
  const std::vector<std::uint8_t> expected = {
      // header
      0x42, 0x54, 2,    0,                                   // magic, version, reserved
      2,    0,    0,    0,                                   // N
      2,    0,    0,    0,                                   // R
      2,    0,    0,    0,    0,    0,    0,    0,           // tick0
      0,    0,    0,    0,    0,    0,    0xE0, 0x3F,        // dt = 0.5
      1,    0,    0,    0,    0xFE, 0xFF, 0xFF, 0xFF, 2, 5,  // run 0: 1 sample, -2, paused, 0x05
      1,    0,    0,    0,    0xFE, 0xFF, 0xFF, 0xFF, 2, 0,  // run 1: 1 sample, -2, paused, 0
      0x80, 0,    0,    0,    0,    0,    0,    0x80,        // lengths, sample 0: L1 = 8, L15 = 8
      0x10, 0,    0,    0,    0,    0,    0,    0,           // lengths, sample 1: L1 = 1
      0,    0,    0,    0,    0,    0,    0,    0x80,        // sample 0 hand_position.x: 2 * bits
      0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0x7F,        // sample 0 command_force.z: negative
      0x02,                                                  // sample 1 hand_position.x: +1
  };
  EXPECT_EQ(blob, expected);
  expect_round_trip(two, "documented");
}

TEST(TelemetryCodecV2, ReadsVersion1AndVersion2Alike) {
  std::vector<Sample> samples;
  for (int k = 0; k < 300; ++k) samples.push_back(make_sample(k));
  const auto v1 = pack_samples(samples, TelemetryLayout::v1);
  const auto v2 = pack_samples(samples, TelemetryLayout::v2);
  EXPECT_EQ(v1[2], 1);
  EXPECT_EQ(v2[2], 2);
  auto a = unpack_samples(v1);
  auto b = unpack_samples(v2);
  ASSERT_TRUE(a.ok() && b.ok());
  ASSERT_EQ(a->size(), b->size());
  for (std::size_t k = 0; k < a->size(); ++k) EXPECT_TRUE(bitwise_equal((*a)[k], (*b)[k]));
}

TEST(TelemetryCodecV2, RejectsDamagedBlocks) {
  std::vector<Sample> samples;
  for (int k = 1000; k < 1030; ++k) samples.push_back(make_sample(k));  // tick0 1000
  for (auto& s : samples) s.safety_flags = 0;
  samples[10].safety_flags = 0x40;  // three runs
  const auto good = packed(samples);
  ASSERT_TRUE(unpack_samples(good).ok());
  const std::uint32_t runs = u32_at(good, 8);
  ASSERT_EQ(runs, 3u);
  const std::size_t run0 = kTelemetryV2HeaderBytes;
  const std::size_t control = run0 + kTelemetryV2RunBytes * runs;

  auto expect_corrupt = [](const std::vector<std::uint8_t>& blob, const std::string& what) {
    auto result = unpack_samples(blob);
    ASSERT_FALSE(result.ok()) << what;
    EXPECT_EQ(result.error().code, "telemetry_corrupt") << what;
    EXPECT_FALSE(packed_sample_count(blob).ok()) << what;
    int visited = 0;
    auto status = for_each_packed_sample(blob, [&](const Sample&) { ++visited; });
    EXPECT_FALSE(status.ok()) << what;
    EXPECT_EQ(visited, 0) << what << ": nothing is delivered from a bad block";
  };

  expect_corrupt(std::vector<std::uint8_t>(good.begin(), good.begin() + 20), "short header");
  auto truncated = good;
  truncated.pop_back();
  expect_corrupt(truncated, "truncated");
  auto longer = good;
  longer.push_back(0);
  expect_corrupt(longer, "trailing byte");
  auto reserved = good;
  reserved[3] = 1;
  expect_corrupt(reserved, "reserved byte");
  auto more = good;
  put_u32_at(more, 4, 31);
  expect_corrupt(more, "count");
  auto huge = good;
  put_u32_at(huge, 4, 0xFFFFFFFF);
  expect_corrupt(huge, "huge count");
  auto no_runs = good;
  put_u32_at(no_runs, 8, 0);
  expect_corrupt(no_runs, "no runs");
  auto too_many_runs = good;
  put_u32_at(too_many_runs, 8, 31);
  expect_corrupt(too_many_runs, "more runs than samples");
  auto empty_run = good;
  put_u32_at(empty_run, run0, 0);
  expect_corrupt(empty_run, "empty run");
  auto short_runs = good;
  put_u32_at(short_runs, run0, u32_at(good, run0) - 1);
  expect_corrupt(short_runs, "runs short of N");
  auto bad_state = good;
  bad_state[run0 + kTelemetryV2RunBytes + 8] = 7;
  expect_corrupt(bad_state, "state");
  for (std::uint8_t nibble = 9; nibble < 16; ++nibble) {
    auto long_residual = good;
    long_residual[control + 8 * 29 + 3] =
        static_cast<std::uint8_t>((long_residual[control + 8 * 29 + 3] & 0x0F) | (nibble << 4));
    expect_corrupt(long_residual, "a length of " + std::to_string(nibble));
  }
  auto lengths_off = good;
  lengths_off[control + 8 * 5] ^= 0x01;  // one byte more or less than the block holds
  expect_corrupt(lengths_off, "lengths do not match the size");
  for (double dt :
       {-1e-3, std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
        std::numeric_limits<double>::denorm_min(), -0.0}) {
    auto bad_dt = good;
    put_u64_at(bad_dt, 20, bits(dt));
    expect_corrupt(bad_dt, "dt " + std::to_string(dt));
  }
  auto tick_without_step = good;
  put_u64_at(tick_without_step, 20, 0);
  expect_corrupt(tick_without_step, "tick0 without dt");
  auto far_tick = good;
  put_u64_at(far_tick, 12, (std::uint64_t{1} << 53) - 29);
  expect_corrupt(far_tick, "tick0 + N beyond 2^53");
  auto newer = good;
  newer[2] = 3;
  expect_corrupt(newer, "version 3");

  // tick0 + N = 2^53 exactly is still readable.
  auto edge = good;
  put_u64_at(edge, 12, (std::uint64_t{1} << 53) - 30);
  EXPECT_TRUE(unpack_samples(edge).ok());
}

TEST(TelemetryCodec, UnpackAppends) {
  std::vector<Sample> first = {make_sample(0)};
  std::vector<Sample> second = {make_sample(1), make_sample(2)};
  std::vector<Sample> out;
  ASSERT_TRUE(unpack_samples(pack_samples(first), out).ok());
  ASSERT_TRUE(unpack_samples(pack_samples(second), out).ok());
  ASSERT_EQ(out.size(), 3u);
  EXPECT_TRUE(same_sample(out[2], second[1]));
}

}  // namespace
}  // namespace bead::db
