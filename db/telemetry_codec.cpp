#include "db/telemetry_codec.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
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

// Version 2: the doubles of a sample, in field order (t_s first).
constexpr int kFields = 16;
constexpr std::size_t kMaxResidualBytes = 8 * kFields;          // of one sample
constexpr std::uint64_t kMaxGridTick = std::uint64_t{1} << 53;  // (double)tick is exact below
constexpr Eigen::Vector3d Sample::*kVectors[5] = {&Sample::hand_position, &Sample::hand_velocity,
                                                  &Sample::interaction_force,
                                                  &Sample::bead_position, &Sample::command_force};
constexpr std::uint64_t kNibbleLow = 0x1111111111111111ULL;
constexpr std::uint64_t kByteLow = 0x0F0F0F0F0F0F0F0FULL;

// ---- little-endian access (memcpy on little-endian hosts) ----

inline std::uint64_t load_le64(const std::uint8_t* p) {
  std::uint64_t v = 0;
  if constexpr (std::endian::native == std::endian::little) {
    std::memcpy(&v, p, 8);
  } else {
    for (int i = 0; i < 8; ++i) v |= static_cast<std::uint64_t>(p[i]) << (8 * i);
  }
  return v;
}

inline void store_le64(std::uint8_t* p, std::uint64_t v) {
  if constexpr (std::endian::native == std::endian::little) {
    std::memcpy(p, &v, 8);
  } else {
    for (int i = 0; i < 8; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
  }
}

inline std::uint32_t load_le32(const std::uint8_t* p) {
  std::uint32_t v = 0;
  if constexpr (std::endian::native == std::endian::little) {
    std::memcpy(&v, p, 4);
  } else {
    for (int i = 0; i < 4; ++i) v |= static_cast<std::uint32_t>(p[i]) << (8 * i);
  }
  return v;
}

inline void store_le32(std::uint8_t* p, std::uint32_t v) {
  if constexpr (std::endian::native == std::endian::little) {
    std::memcpy(p, &v, 4);
  } else {
    for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
  }
}

inline std::uint64_t bits(double v) {
  return std::bit_cast<std::uint64_t>(v);
}

inline void put_f64(std::uint8_t* p, double v) {
  store_le64(p, bits(v));
}

inline double get_f64(const std::uint8_t* p) {
  return std::bit_cast<double>(load_le64(p));
}

inline void put_vec3(std::uint8_t* p, const Eigen::Vector3d& v) {
  put_f64(p, v.x());
  put_f64(p + 8, v.y());
  put_f64(p + 16, v.z());
}

inline Eigen::Vector3d get_vec3(const std::uint8_t* p) {
  return {get_f64(p), get_f64(p + 8), get_f64(p + 16)};
}

Error corrupt(std::string message) {
  return Error{engine::ErrorCode::telemetry_corrupt, "telemetry block: " + std::move(message), ""};
}

std::uint32_t clamp_count(std::size_t n) {
  return static_cast<std::uint32_t>(
      std::min<std::size_t>(n, std::numeric_limits<std::uint32_t>::max()));
}

void write_magic(std::uint8_t* p, TelemetryLayout layout) {
  p[0] = kMagic0;
  p[1] = kMagic1;
  p[2] = static_cast<std::uint8_t>(layout);
  p[3] = 0;
}

// ---- version 1 ----

void encode_v1(const Sample& s, std::uint8_t* p) {
  put_f64(p, s.t_s);
  put_vec3(p + 8, s.hand_position);
  put_vec3(p + 32, s.hand_velocity);
  put_vec3(p + 56, s.interaction_force);
  put_vec3(p + 80, s.bead_position);
  put_vec3(p + 104, s.command_force);
  store_le32(p + 128, static_cast<std::uint32_t>(s.trial_index));
  p[132] = static_cast<std::uint8_t>(s.state);
  p[133] = s.safety_flags;
}

void decode_v1(const std::uint8_t* p, Sample& s) {
  s.t_s = get_f64(p);
  s.hand_position = get_vec3(p + 8);
  s.hand_velocity = get_vec3(p + 32);
  s.interaction_force = get_vec3(p + 56);
  s.bead_position = get_vec3(p + 80);
  s.command_force = get_vec3(p + 104);
  s.trial_index = static_cast<std::int32_t>(load_le32(p + 128));
  s.state = static_cast<engine::SessionState>(p[132]);
  s.safety_flags = p[133];
}

void pack_v1(std::span<const Sample> samples, std::vector<std::uint8_t>& out) {
  const std::uint32_t count = clamp_count(samples.size());
  out.resize(packed_size_v1(count));
  std::uint8_t* p = out.data();
  write_magic(p, TelemetryLayout::v1);
  store_le32(p + 4, count);
  p += kTelemetryV1HeaderBytes;
  for (std::uint32_t k = 0; k < count; ++k, p += kTelemetryV1SampleBytes) encode_v1(samples[k], p);
}

// Checks the size and every state byte of a version-1 block; returns the sample count.
Result<std::uint32_t> validate_v1(std::span<const std::uint8_t> blob) {
  const std::uint32_t count = load_le32(blob.data() + 4);
  if (blob.size() != packed_size_v1(count)) {
    return corrupt("size " + std::to_string(blob.size()) + " bytes does not match " +
                   std::to_string(count) + " samples (" + std::to_string(packed_size_v1(count)) +
                   " bytes expected)");
  }
  const std::uint8_t* p = blob.data() + kTelemetryV1HeaderBytes;
  for (std::uint32_t k = 0; k < count; ++k, p += kTelemetryV1SampleBytes) {
    if (p[132] > kLastState) {
      return corrupt("sample " + std::to_string(k) + " has an unknown state value " +
                     std::to_string(p[132]));
    }
  }
  return count;
}

// ---- version 2 ----

inline void gather(const Sample& s, std::uint64_t (&u)[kFields]) {
  u[0] = bits(s.t_s);
  for (int v = 0; v < 5; ++v) {
    const Eigen::Vector3d& x = s.*kVectors[v];
    u[1 + 3 * v] = bits(x.x());
    u[2 + 3 * v] = bits(x.y());
    u[3 + 3 * v] = bits(x.z());
  }
}

inline void scatter(const std::uint64_t (&u)[kFields], Sample& s) {
  s.t_s = std::bit_cast<double>(u[0]);
  for (int v = 0; v < 5; ++v) {
    Eigen::Vector3d& x = s.*kVectors[v];
    x.x() = std::bit_cast<double>(u[1 + 3 * v]);
    x.y() = std::bit_cast<double>(u[2 + 3 * v]);
    x.z() = std::bit_cast<double>(u[3 + 3 * v]);
  }
}

// The number of low-order bytes needed to hold r (0 for 0).
inline unsigned significant_bytes(std::uint64_t r) {
  return static_cast<unsigned>(71 - std::countl_zero(r)) >> 3;
}

// The prediction of a field's bits from its bits in the previous two samples, in modulo-2^64
// integer arithmetic (exact everywhere): 2*last - before. With last = before = 0 for sample 0
// and before = last for sample 1, that is 0 for sample 0 and the previous bits for sample 1.
inline std::uint64_t predict(std::uint64_t last, std::uint64_t before) {
  return 2 * last - before;
}

// Differences as unsigned numbers with small magnitudes near 0: 0, -1, 1, -2, ... -> 0, 1, 2, 3.
inline std::uint64_t zigzag(std::uint64_t d) {
  return (d << 1) ^ (std::uint64_t{0} - (d >> 63));
}

inline std::uint64_t unzigzag(std::uint64_t z) {
  return (z >> 1) ^ (std::uint64_t{0} - (z & 1));
}

// The predicted time of sample k on the grid (tick0, dt). One IEEE multiply of exactly
// representable operands: the same bits on every conforming platform.
inline std::uint64_t grid_time_bits(std::uint64_t tick0, double dt, std::uint64_t k) {
  return bits(static_cast<double>(tick0 + k) * dt);
}

inline bool same_run(const Sample& a, const Sample& b) {
  return a.trial_index == b.trial_index && a.state == b.state && a.safety_flags == b.safety_flags;
}

// A time grid on which the first two samples lie exactly, if there is one: dt = 1/rate for a
// whole rate in Hz (the engine's dt is 1.0 / control_rate_hz and t_s = ticks * dt).
bool find_grid(std::span<const Sample> samples, std::uint64_t& tick0, double& dt) {
  if (samples.size() < 2) return false;
  const double t0 = samples[0].t_s;
  const double t1 = samples[1].t_s;
  const double step = t1 - t0;
  if (!std::isfinite(t0) || !std::isfinite(t1) || !(t0 >= 0.0) || !(step > 0.0)) return false;
  const double rate = std::nearbyint(1.0 / step);
  if (!(rate >= 1.0 && rate <= 1e9)) return false;
  const double d = 1.0 / rate;
  const double q = std::nearbyint(t0 / d);
  if (!(q >= 0.0 && q < static_cast<double>(kMaxGridTick - samples.size()))) return false;
  const auto first = static_cast<std::uint64_t>(q);
  if (grid_time_bits(first, d, 0) != bits(t0) || grid_time_bits(first, d, 1) != bits(t1)) {
    return false;
  }
  tick0 = first;
  dt = d;
  return true;
}

void pack_v2(std::span<const Sample> samples, std::vector<std::uint8_t>& out) {
  const std::uint32_t n = clamp_count(samples.size());
  samples = samples.first(n);
  std::uint32_t runs = 0;
  for (std::uint32_t k = 0; k < n; ++k) {
    if (k == 0 || !same_run(samples[k], samples[k - 1])) ++runs;
  }
  std::uint64_t tick0 = 0;
  double dt = 0.0;
  const bool grid = find_grid(samples, tick0, dt);

  const std::size_t control = kTelemetryV2HeaderBytes + kTelemetryV2RunBytes * runs;
  const std::size_t residuals = control + 8 * static_cast<std::size_t>(n);
  // Room for every residual at 8 bytes: each is stored whole and the cursor then advances by
  // its length. Trimmed at the end.
  out.resize(residuals + kMaxResidualBytes * n);
  std::uint8_t* p = out.data();
  write_magic(p, TelemetryLayout::v2);
  store_le32(p + 4, n);
  store_le32(p + 8, runs);
  store_le64(p + 12, tick0);
  put_f64(p + 20, dt);

  std::uint8_t* run = p + kTelemetryV2HeaderBytes;
  for (std::uint32_t k = 0; k < n;) {
    std::uint32_t end = k + 1;
    while (end < n && same_run(samples[end], samples[k])) ++end;
    store_le32(run, end - k);
    store_le32(run + 4, static_cast<std::uint32_t>(samples[k].trial_index));
    run[8] = static_cast<std::uint8_t>(samples[k].state);
    run[9] = samples[k].safety_flags;
    run += kTelemetryV2RunBytes;
    k = end;
  }

  std::uint8_t* lengths = p + control;
  std::uint8_t* cursor = p + residuals;
  // last[f], before[f]: the bits of field f in the previous two samples (see predict()).
  std::uint64_t last[kFields] = {};
  std::uint64_t before[kFields] = {};
  std::uint64_t u[kFields];
  for (std::uint32_t k = 0; k < n; ++k) {
    gather(samples[k], u);
    std::uint64_t nibbles = 0;
    for (int f = 0; f < kFields; ++f) {
      const std::uint64_t base =
          f == 0 && grid ? grid_time_bits(tick0, dt, k) : predict(last[f], before[f]);
      const std::uint64_t r = zigzag(u[f] - base);
      const unsigned len = significant_bytes(r);
      store_le64(cursor, r);
      cursor += len;
      nibbles |= static_cast<std::uint64_t>(len) << (4 * f);
      before[f] = k == 0 ? u[f] : last[f];
      last[f] = u[f];
    }
    store_le64(lengths, nibbles);
    lengths += 8;
  }
  out.resize(static_cast<std::size_t>(cursor - out.data()));
}

struct V2Header {
  std::uint32_t count = 0;
  std::uint32_t runs = 0;
  std::uint64_t tick0 = 0;
  double dt = 0.0;
  std::size_t control = 0;    // offset of the lengths
  std::size_t residuals = 0;  // offset of the residuals
};

// Checks everything of a version-2 block but the values themselves.
Result<V2Header> validate_v2(std::span<const std::uint8_t> blob) {
  const std::uint8_t* p = blob.data();
  if (blob.size() < kTelemetryV2HeaderBytes) {
    return corrupt("shorter than its " + std::to_string(kTelemetryV2HeaderBytes) +
                   "-byte header (" + std::to_string(blob.size()) + " bytes)");
  }
  if (p[3] != 0) return corrupt("reserved byte is " + std::to_string(p[3]) + ", not 0");
  V2Header h;
  h.count = load_le32(p + 4);
  h.runs = load_le32(p + 8);
  h.tick0 = load_le64(p + 12);
  h.dt = get_f64(p + 20);
  if ((h.count == 0) != (h.runs == 0) || h.runs > h.count) {
    return corrupt(std::to_string(h.runs) + " runs for " + std::to_string(h.count) + " samples");
  }
  if (bits(h.dt) == 0) {
    if (h.tick0 != 0) return corrupt("a first tick without a time step");
  } else if (!std::isnormal(h.dt) || !(h.dt > 0.0)) {
    return corrupt("time step is not a positive normal number");
  } else if (h.tick0 > kMaxGridTick - h.count) {
    return corrupt("first tick " + std::to_string(h.tick0) + " is beyond 2^53");
  }
  h.control = kTelemetryV2HeaderBytes + kTelemetryV2RunBytes * static_cast<std::size_t>(h.runs);
  h.residuals = h.control + 8 * static_cast<std::size_t>(h.count);
  if (h.residuals > blob.size()) {
    return corrupt("size " + std::to_string(blob.size()) + " bytes is shorter than the runs and " +
                   "lengths of " + std::to_string(h.count) + " samples (" +
                   std::to_string(h.residuals) + " bytes)");
  }
  std::uint64_t covered = 0;
  const std::uint8_t* run = p + kTelemetryV2HeaderBytes;
  for (std::uint32_t i = 0; i < h.runs; ++i, run += kTelemetryV2RunBytes) {
    const std::uint32_t length = load_le32(run);
    if (length == 0) return corrupt("run " + std::to_string(i) + " is empty");
    if (run[8] > kLastState) {
      return corrupt("run " + std::to_string(i) + " has an unknown state value " +
                     std::to_string(run[8]));
    }
    covered += length;
  }
  if (covered != h.count) {
    return corrupt("runs cover " + std::to_string(covered) + " samples, the header says " +
                   std::to_string(h.count));
  }
  std::uint64_t payload = 0;
  const std::uint8_t* lengths = p + h.control;
  for (std::uint32_t k = 0; k < h.count; ++k, lengths += 8) {
    const std::uint64_t x = load_le64(lengths);
    // A nibble above 8 has bit 3 and one of bits 0-2 set.
    if (((x >> 3) & (x | (x >> 1) | (x >> 2)) & kNibbleLow) != 0) {
      return corrupt("sample " + std::to_string(k) + " has a residual longer than 8 bytes");
    }
    const std::uint64_t pairs = (x & kByteLow) + ((x >> 4) & kByteLow);  // 8 bytes, each <= 16
    payload += (pairs * 0x0101010101010101ULL) >> 56;
  }
  if (h.residuals + payload != blob.size()) {
    return corrupt("size " + std::to_string(blob.size()) + " bytes does not match " +
                   std::to_string(h.count) + " samples (" + std::to_string(h.residuals + payload) +
                   " bytes expected)");
  }
  return h;
}

constexpr std::uint64_t kLowBytes[9] = {0,
                                        0xFF,
                                        0xFFFF,
                                        0xFFFFFF,
                                        0xFFFFFFFF,
                                        0xFFFFFFFFFF,
                                        0xFFFFFFFFFFFF,
                                        0xFFFFFFFFFFFFFF,
                                        0xFFFFFFFFFFFFFFFF};

// Decodes a validated version-2 block, calling sink(const Sample&) for each sample in order.
template <class Sink>
void decode_v2(std::span<const std::uint8_t> blob, const V2Header& h, Sink&& sink) {
  const std::uint8_t* run = blob.data() + kTelemetryV2HeaderBytes;
  const std::uint8_t* lengths = blob.data() + h.control;
  const std::uint8_t* cursor = blob.data() + h.residuals;
  const std::uint8_t* const end = blob.data() + blob.size();
  const bool grid = bits(h.dt) != 0;
  std::uint64_t last[kFields] = {};
  std::uint64_t before[kFields] = {};
  std::uint64_t value[kFields];
  std::uint64_t r[kFields];
  std::uint32_t run_left = 0;
  Sample s;
  for (std::uint32_t k = 0; k < h.count; ++k, lengths += 8) {
    if (run_left == 0) {
      run_left = load_le32(run);
      s.trial_index = static_cast<std::int32_t>(load_le32(run + 4));
      s.state = static_cast<engine::SessionState>(run[8]);
      s.safety_flags = run[9];
      run += kTelemetryV2RunBytes;
    }
    --run_left;
    const std::uint64_t x = load_le64(lengths);
    if (end - cursor >= static_cast<std::ptrdiff_t>(kMaxResidualBytes)) {
      // Every 8-byte load stays inside the block.
      for (int f = 0; f < kFields; ++f) {
        const auto len = static_cast<unsigned>((x >> (4 * f)) & 15);
        r[f] = load_le64(cursor) & kLowBytes[len];
        cursor += len;
      }
    } else {
      for (int f = 0; f < kFields; ++f) {
        const auto len = static_cast<unsigned>((x >> (4 * f)) & 15);
        std::uint64_t v = 0;
        for (unsigned i = 0; i < len; ++i) v |= static_cast<std::uint64_t>(cursor[i]) << (8 * i);
        r[f] = v;
        cursor += len;
      }
    }
    for (int f = 0; f < kFields; ++f) {
      const std::uint64_t base =
          f == 0 && grid ? grid_time_bits(h.tick0, h.dt, k) : predict(last[f], before[f]);
      value[f] = base + unzigzag(r[f]);
      before[f] = k == 0 ? value[f] : last[f];
      last[f] = value[f];
    }
    scatter(value, s);
    sink(static_cast<const Sample&>(s));
  }
}

// ---- both ----

struct Parsed {
  TelemetryLayout layout = TelemetryLayout::v1;
  std::uint32_t count = 0;
  V2Header v2;
};

Result<Parsed> parse(std::span<const std::uint8_t> blob) {
  if (blob.size() < kTelemetryV1HeaderBytes) {
    return corrupt("shorter than its " + std::to_string(kTelemetryV1HeaderBytes) +
                   "-byte header (" + std::to_string(blob.size()) + " bytes)");
  }
  if (blob[0] != kMagic0 || blob[1] != kMagic1) return corrupt("bad magic (not a Bead block)");
  Parsed parsed;
  if (blob[2] == static_cast<std::uint8_t>(TelemetryLayout::v1)) {
    auto count = validate_v1(blob);
    if (!count) return count.error();
    parsed.count = *count;
    return parsed;
  }
  if (blob[2] == static_cast<std::uint8_t>(TelemetryLayout::v2)) {
    auto header = validate_v2(blob);
    if (!header) return header.error();
    parsed.layout = TelemetryLayout::v2;
    parsed.count = header->count;
    parsed.v2 = *header;
    return parsed;
  }
  return corrupt("layout version " + std::to_string(blob[2]) +
                 ", this build reads versions 1 and 2 (written by a newer bead?)");
}

template <class Sink>
void decode(std::span<const std::uint8_t> blob, const Parsed& parsed, Sink&& sink) {
  if (parsed.layout == TelemetryLayout::v2) {
    decode_v2(blob, parsed.v2, sink);
    return;
  }
  Sample sample;
  const std::uint8_t* p = blob.data() + kTelemetryV1HeaderBytes;
  for (std::uint32_t k = 0; k < parsed.count; ++k, p += kTelemetryV1SampleBytes) {
    decode_v1(p, sample);
    sink(static_cast<const Sample&>(sample));
  }
}

}  // namespace

void pack_samples(std::span<const Sample> samples, std::vector<std::uint8_t>& out,
                  TelemetryLayout layout) {
  if (layout == TelemetryLayout::v1) {
    pack_v1(samples, out);
  } else {
    pack_v2(samples, out);
  }
}

std::vector<std::uint8_t> pack_samples(std::span<const Sample> samples, TelemetryLayout layout) {
  std::vector<std::uint8_t> out;
  pack_samples(samples, out, layout);
  return out;
}

Result<std::uint32_t> packed_sample_count(std::span<const std::uint8_t> blob) {
  auto parsed = parse(blob);
  if (!parsed) return parsed.error();
  return parsed->count;
}

Status unpack_samples(std::span<const std::uint8_t> blob, std::vector<Sample>& out) {
  auto parsed = parse(blob);
  if (!parsed) return parsed.error();
  out.reserve(out.size() + parsed->count);
  decode(blob, *parsed, [&out](const Sample& s) { out.push_back(s); });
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
  auto parsed = parse(blob);
  if (!parsed) return parsed.error();
  decode(blob, *parsed, visit);
  return engine::Ok{};
}

}  // namespace bead::db
