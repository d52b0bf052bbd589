#pragma once

// Packing of engine::Sample runs into the BLOBs of the telemetry table.
//
// Telemetry BLOB layout, version 1. All integers are unsigned unless noted, all multi-byte
// values little-endian, doubles are IEEE-754 binary64 stored bit-for-bit (so unpacking is
// exact, NaN payloads and -0.0 included). No padding, no compression.
//
//   Header, 8 bytes
//     offset  size  field
//          0     2  magic: the ASCII bytes 'B' 'T' (0x42 0x54)
//          2     1  layout version: 1
//          3     1  reserved: 0
//          4     4  N, the number of samples (uint32)
//   then N sample records of 134 bytes each, in time order; record k starts at 8 + 134*k
//     offset  size  field                    unit
//          0     8  t_s                      s, session time (double)
//          8    24  hand_position x, y, z    m (3 doubles)
//         32    24  hand_velocity x, y, z    m/s
//         56    24  interaction_force x,y,z  N, measured by the force sensor
//         80    24  bead_position x, y, z    m
//        104    24  command_force x, y, z    N, after the safety limits
//        128     4  trial_index              int32, two's complement; -1 between movements
//        132     1  state                    engine::SessionState numeric value (0 created,
//                                            1 running, 2 paused, 3 completed, 4 stopped,
//                                            5 aborted, 6 interrupted)
//        133     1  safety_flags             engine/control/safety_limits.hpp SafetyFlag bits
//
// The total size is exactly 8 + 134*N bytes; anything else is rejected. A reader must check
// the magic and the version: a later layout gets a new version number and this reader refuses
// it with a clear error instead of misreading it.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include "engine/core/result.hpp"
#include "engine/therapy/sample.hpp"

namespace bead::db {

inline constexpr std::uint8_t kTelemetryLayoutVersion = 1;
inline constexpr std::size_t kTelemetryHeaderBytes = 8;
inline constexpr std::size_t kTelemetrySampleBytes = 134;

// Bytes needed for `sample_count` samples.
constexpr std::size_t packed_size(std::size_t sample_count) {
  return kTelemetryHeaderBytes + kTelemetrySampleBytes * sample_count;
}

// Packs `samples` (at most 2^32 - 1) into `out`, replacing its contents (its capacity is
// reused, so a writer can pack without allocating once warmed up).
void pack_samples(std::span<const engine::Sample> samples, std::vector<std::uint8_t>& out);
std::vector<std::uint8_t> pack_samples(std::span<const engine::Sample> samples);

// The number of samples in a packed BLOB, after checking its header and size.
// Errors: "telemetry_corrupt".
engine::Result<std::uint32_t> packed_sample_count(std::span<const std::uint8_t> blob);

// Unpacks every sample (appended to `out`) / calls `visit` for each sample in order. The whole
// BLOB is validated before the first sample is delivered. Errors: "telemetry_corrupt" (bad
// magic, unknown version, wrong size, a state byte that names no SessionState).
engine::Status unpack_samples(std::span<const std::uint8_t> blob, std::vector<engine::Sample>& out);
engine::Result<std::vector<engine::Sample>> unpack_samples(std::span<const std::uint8_t> blob);
engine::Status for_each_packed_sample(std::span<const std::uint8_t> blob,
                                      const std::function<void(const engine::Sample&)>& visit);

}  // namespace bead::db
