// A therapist's change of a setting during a session (docs/api.md "Live assistance": the
// assistance, the guidance stiffness's share of the plan's), on its way from a request to the
// tick: one 64-bit atomic word holding the new value (0..1, to a ten-thousandth), who asked (a
// user id) and a count, so that any thread may write it without a lock and the tick reads it
// whole. A write between two ticks replaces the one before.
#pragma once

#include <atomic>
#include <cstdint>
#include <optional>

namespace bead::engine {

class LiveSetting {
 public:
  struct Change {
    double value = 1.0;        // 0..1
    std::int64_t by_user = 0;  // 0: not known
  };
  // `value` is clamped to 0..1 (not finite: 1); `by_user` is kept below 2^39.
  void request(double value, std::int64_t by_user);
  // The tick: the change written since `seen` (which it then updates), or nothing.
  std::optional<Change> take(std::uint64_t& seen) const;

 private:
  std::atomic<std::uint64_t> word_{0};
  std::atomic<std::uint64_t> count_{0};
};

}  // namespace bead::engine
