#include "db/telemetry_codec.hpp"

#include <algorithm>
#include <bit>
#include <limits>
#include <string>

namespace bead::db {

using engine::Error;
using engine::Result;
using engine::Sample;
using engine::Status;

namespace {

constexpr std::uint8_t kMagic0 = 0x42;  // 'B'
constexpr std::uint8_t kMagic1 = 0x54;  // 'T'
constexpr std::uint8_t kLastState = static_cast<std::uint8_t>(engine::SessionState::interrupted);

inline void put_u32(std::uint8_t* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}

inline void put_u64(std::uint8_t* p, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}

inline void put_f64(std::uint8_t* p, double v) {
  put_u64(p, std::bit_cast<std::uint64_t>(v));
}

inline void put_vec3(std::uint8_t* p, const Eigen::Vector3d& v) {
  put_f64(p, v.x());
  put_f64(p + 8, v.y());
  put_f64(p + 16, v.z());
}

inline std::uint32_t get_u32(const std::uint8_t* p) {
  std::uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= static_cast<std::uint32_t>(p[i]) << (8 * i);
  return v;
}

inline std::uint64_t get_u64(const std::uint8_t* p) {
  std::uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v |= static_cast<std::uint64_t>(p[i]) << (8 * i);
  return v;
}

inline double get_f64(const std::uint8_t* p) {
  return std::bit_cast<double>(get_u64(p));
}

inline Eigen::Vector3d get_vec3(const std::uint8_t* p) {
  return {get_f64(p), get_f64(p + 8), get_f64(p + 16)};
}

void encode(const Sample& s, std::uint8_t* p) {
  put_f64(p, s.t_s);
  put_vec3(p + 8, s.hand_position);
  put_vec3(p + 32, s.hand_velocity);
  put_vec3(p + 56, s.interaction_force);
  put_vec3(p + 80, s.bead_position);
  put_vec3(p + 104, s.command_force);
  put_u32(p + 128, static_cast<std::uint32_t>(s.trial_index));
  p[132] = static_cast<std::uint8_t>(s.state);
  p[133] = s.safety_flags;
}

void decode(const std::uint8_t* p, Sample& s) {
  s.t_s = get_f64(p);
  s.hand_position = get_vec3(p + 8);
  s.hand_velocity = get_vec3(p + 32);
  s.interaction_force = get_vec3(p + 56);
  s.bead_position = get_vec3(p + 80);
  s.command_force = get_vec3(p + 104);
  s.trial_index = static_cast<std::int32_t>(get_u32(p + 128));
  s.state = static_cast<engine::SessionState>(p[132]);
  s.safety_flags = p[133];
}

Error corrupt(std::string message) {
  return Error{"telemetry_corrupt", "telemetry block: " + std::move(message), ""};
}

// Checks the header, the size and every state byte; returns the sample count.
Result<std::uint32_t> validate(std::span<const std::uint8_t> blob) {
  if (blob.size() < kTelemetryHeaderBytes) {
    return corrupt("shorter than its " + std::to_string(kTelemetryHeaderBytes) + "-byte header (" +
                   std::to_string(blob.size()) + " bytes)");
  }
  if (blob[0] != kMagic0 || blob[1] != kMagic1) return corrupt("bad magic (not a Bead block)");
  if (blob[2] != kTelemetryLayoutVersion) {
    return corrupt("layout version " + std::to_string(blob[2]) + ", this build reads version " +
                   std::to_string(kTelemetryLayoutVersion) + " (written by a newer bead?)");
  }
  const std::uint32_t count = get_u32(blob.data() + 4);
  if (blob.size() != packed_size(count)) {
    return corrupt("size " + std::to_string(blob.size()) + " bytes does not match " +
                   std::to_string(count) + " samples (" + std::to_string(packed_size(count)) +
                   " bytes expected)");
  }
  const std::uint8_t* p = blob.data() + kTelemetryHeaderBytes;
  for (std::uint32_t k = 0; k < count; ++k, p += kTelemetrySampleBytes) {
    if (p[132] > kLastState) {
      return corrupt("sample " + std::to_string(k) + " has an unknown state value " +
                     std::to_string(p[132]));
    }
  }
  return count;
}

}  // namespace

void pack_samples(std::span<const Sample> samples, std::vector<std::uint8_t>& out) {
  const auto count = static_cast<std::uint32_t>(
      std::min<std::size_t>(samples.size(), std::numeric_limits<std::uint32_t>::max()));
  out.resize(packed_size(count));
  std::uint8_t* p = out.data();
  p[0] = kMagic0;
  p[1] = kMagic1;
  p[2] = kTelemetryLayoutVersion;
  p[3] = 0;
  put_u32(p + 4, count);
  p += kTelemetryHeaderBytes;
  for (std::uint32_t k = 0; k < count; ++k, p += kTelemetrySampleBytes) encode(samples[k], p);
}

std::vector<std::uint8_t> pack_samples(std::span<const Sample> samples) {
  std::vector<std::uint8_t> out;
  pack_samples(samples, out);
  return out;
}

Result<std::uint32_t> packed_sample_count(std::span<const std::uint8_t> blob) {
  return validate(blob);
}

Status unpack_samples(std::span<const std::uint8_t> blob, std::vector<Sample>& out) {
  auto count = validate(blob);
  if (!count) return count.error();
  const std::size_t first = out.size();
  out.resize(first + *count);
  const std::uint8_t* p = blob.data() + kTelemetryHeaderBytes;
  for (std::uint32_t k = 0; k < *count; ++k, p += kTelemetrySampleBytes) decode(p, out[first + k]);
  return engine::Ok{};
}

Result<std::vector<Sample>> unpack_samples(std::span<const std::uint8_t> blob) {
  std::vector<Sample> out;
  auto status = unpack_samples(blob, out);
  if (!status) return status.error();
  return out;
}

Status for_each_packed_sample(std::span<const std::uint8_t> blob,
                              const std::function<void(const Sample&)>& visit) {
  auto count = validate(blob);
  if (!count) return count.error();
  Sample sample;
  const std::uint8_t* p = blob.data() + kTelemetryHeaderBytes;
  for (std::uint32_t k = 0; k < *count; ++k, p += kTelemetrySampleBytes) {
    decode(p, sample);
    visit(sample);
  }
  return engine::Ok{};
}

}  // namespace bead::db
