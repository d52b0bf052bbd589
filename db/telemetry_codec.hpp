#pragma once

// Packing of engine::Sample runs into the BLOBs of the telemetry table.
//
// Two layouts exist; pack_samples writes version 2, the readers accept both (databases written
// before version 2 keep version-1 blocks). Both are lossless: every double comes back bit for
// bit (NaN payloads and -0.0 included). All integers are unsigned unless noted, all multi-byte
// values little-endian, no padding. docs/architecture.md "Telemetry BLOB layout" has the same
// description.
//
// Common to both: bytes 0-1 are the magic 'B' 'T' (0x42 0x54), byte 2 the layout version.
// A reader must check both: a later layout gets a new version number and this reader refuses it
// with a clear error instead of misreading it.
//
// Version 1: fixed-size records, 8 + 134*N bytes.
//   Header, 8 bytes
//     offset  size  field
//          0     2  magic 'B' 'T'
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
//   The total size is exactly 8 + 134*N bytes; anything else is rejected.
//
// Version 2: the 16 doubles of each sample as residuals from a prediction with their leading
// zero bytes left out, the three small fields as runs; about 85 bytes per sample for recorded
// sessions (1 kHz).
//   Header, 28 bytes
//     offset  size  field
//          0     2  magic 'B' 'T'
//          2     1  layout version: 2
//          3     1  reserved: 0
//          4     4  N, the number of samples (uint32)
//          8     4  R, the number of runs (uint32): 0 when N is 0, else 1..N
//         12     8  tick0 (uint64)  } the time grid: sample k is predicted at
//         20     8  dt (double)     } p_k = (double)(tick0 + k) * dt
//   Runs, R records of 10 bytes from offset 28: consecutive samples with the same three fields
//          0     4  length: how many samples (uint32, >= 1; the lengths add up to N)
//          4     4  trial_index (int32)
//          8     1  state (as in version 1)
//          9     1  safety_flags
//   Lengths, 8*N bytes from offset C = 28 + 10*R: for sample k, the 8 bytes at C + 8*k hold
//   16 four-bit lengths L_0..L_15 (L_f in the low nibble of byte f/2 when f is even, in the
//   high nibble when f is odd), one per field f in the order
//     0 t_s, 1-3 hand_position x y z, 4-6 hand_velocity, 7-9 interaction_force,
//     10-12 bead_position, 13-15 command_force;
//   each L_f is 0..8.
//   Residuals from offset C + 8*N: sample after sample, field after field, the L_f low-order
//   bytes of the field's residual r, a uint64 whose other 8 - L_f bytes are zero. All of the
//   following is uint64 arithmetic modulo 2^64 on the doubles' bit patterns u: r is the
//   zigzag form of the difference d = u - b from the prediction b,
//     r = (d << 1) XOR (0 - (d >> 63)),   so   u = b + ((r >> 1) XOR (0 - (r AND 1))),
//   and b is, for t_s when dt is not zero, the bits of p_k; for the other fields, and for t_s
//   when dt is zero, 0 in sample 0, the field's u of sample 0 in sample 1 and
//   2*u[k-1] - u[k-2] in sample k >= 2.
//   The total size is exactly C + 8*N + (the sum of all L_f). The writer chooses each L_f as
//   small as possible and takes dt = 1/rate (rate a whole number of Hz) with tick0 such that
//   p_k is t_s exactly for the first two samples, or dt = 0 and tick0 = 0 when no such grid
//   exists. Readers refuse: a nonzero reserved byte, R = 0 with N > 0 or R > N, a run of
//   length 0, lengths that do not add up to N, a state byte that names no SessionState, an L_f
//   above 8, dt neither +0.0 nor a positive normal double, tick0 not 0 when dt is 0,
//   tick0 + N above 2^53, and any other size.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include "engine/core/result.hpp"
#include "engine/therapy/sample.hpp"

namespace bead::db {

enum class TelemetryLayout : std::uint8_t { v1 = 1, v2 = 2 };

// The layout pack_samples writes.
inline constexpr TelemetryLayout kTelemetryLayout = TelemetryLayout::v2;
inline constexpr std::uint8_t kTelemetryLayoutVersion = static_cast<std::uint8_t>(kTelemetryLayout);

inline constexpr std::size_t kTelemetryV1HeaderBytes = 8;
inline constexpr std::size_t kTelemetryV1SampleBytes = 134;
inline constexpr std::size_t kTelemetryV2HeaderBytes = 28;
inline constexpr std::size_t kTelemetryV2RunBytes = 10;

// Bytes of `sample_count` samples in version 1.
constexpr std::size_t packed_size_v1(std::size_t sample_count) {
  return kTelemetryV1HeaderBytes + kTelemetryV1SampleBytes * sample_count;
}
// The most bytes `sample_count` samples take in version 2 (every sample its own run, every
// residual 8 bytes).
constexpr std::size_t max_packed_size_v2(std::size_t sample_count) {
  return kTelemetryV2HeaderBytes + (kTelemetryV2RunBytes + 8 + 16 * 8) * sample_count;
}

// Packs `samples` (at most 2^32 - 1) into `out`, replacing its contents (its capacity is
// reused, so a writer can pack without allocating once warmed up). Writes `layout`; version 1
// only for tests and tools that need old blocks.
void pack_samples(std::span<const engine::Sample> samples, std::vector<std::uint8_t>& out,
                  TelemetryLayout layout = kTelemetryLayout);
std::vector<std::uint8_t> pack_samples(std::span<const engine::Sample> samples,
                                       TelemetryLayout layout = kTelemetryLayout);

// The number of samples in a packed BLOB (either version), after checking all of it but the
// values themselves. Errors: "telemetry_corrupt".
engine::Result<std::uint32_t> packed_sample_count(std::span<const std::uint8_t> blob);

// Unpacks every sample (appended to `out`) / calls `visit` for each sample in order. The whole
// BLOB is validated before the first sample is delivered. Errors: "telemetry_corrupt" (bad
// magic, unknown version, wrong size, a state byte that names no SessionState, and for version
// 2 the checks listed above).
engine::Status unpack_samples(std::span<const std::uint8_t> blob, std::vector<engine::Sample>& out);
engine::Result<std::vector<engine::Sample>> unpack_samples(std::span<const std::uint8_t> blob);
engine::Status for_each_packed_sample(std::span<const std::uint8_t> blob,
                                      const std::function<void(const engine::Sample&)>& visit);

}  // namespace bead::db
