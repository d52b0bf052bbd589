#include "db/telemetry_codec.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <cstring>
#include <limits>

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
  EXPECT_EQ(blob.size(), packed_size(samples.size()));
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

  auto back = unpack_samples(pack_samples(samples));
  ASSERT_TRUE(back.ok());
  ASSERT_EQ(back->size(), 2u);
  EXPECT_TRUE(bitwise_equal((*back)[0], s));
  EXPECT_TRUE(bitwise_equal((*back)[1], t));
}

TEST(TelemetryCodec, LayoutMatchesTheDocumentedBytes) {
  Sample s;
  s.t_s = 1.0;                         // 0x3FF0000000000000
  s.hand_position = {2.0, 0.0, 0.0};   // 0x4000000000000000
  s.command_force = {0.0, 0.0, -2.0};  // 0xC000000000000000
  s.trial_index = -2;                  // 0xFFFFFFFE
  s.state = SessionState::paused;      // 2
  s.safety_flags = 0x05;
  const std::vector<Sample> one = {s};
  const auto blob = pack_samples(one);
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
  EXPECT_EQ(blob.size(), kTelemetryHeaderBytes);
  auto count = packed_sample_count(blob);
  ASSERT_TRUE(count.ok());
  EXPECT_EQ(*count, 0u);
}

TEST(TelemetryCodec, PackReusesTheBuffer) {
  std::vector<Sample> samples = {make_sample(1), make_sample(2)};
  std::vector<std::uint8_t> buffer(10000, 0xAA);
  pack_samples(samples, buffer);
  EXPECT_EQ(buffer.size(), packed_size(2));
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

TEST(TelemetryCodec, RejectsDamagedBlocks) {
  std::vector<Sample> samples = {make_sample(0), make_sample(1), make_sample(2)};
  const auto good = pack_samples(samples);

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
  newer[2] = 2;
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
  EXPECT_NE(newer_result.error().message.find("version 2"), std::string::npos)
      << newer_result.error().message;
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
