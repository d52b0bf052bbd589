// The therapist's change of assistance during a session (docs/api.md "Live assistance"), on its
// way from a request to the tick: one 64-bit atomic word holding the new assistance (to a
// ten-thousandth), who asked (a user id) and a count, so that any thread may write it without
// a lock and the tick reads it whole. A write between two ticks replaces the one before.
#pragma once

#include <atomic>
#include <cstdint>
#include <optional>

namespace bead::engine {

class LiveAssistance {
 public:
  struct Change {
    double assistance = 1.0;   // 0..1
    std::int64_t by_user = 0;  // 0: not known
  };
  // `assistance` is clamped to 0..1; `by_user` is kept below 2^39.
  void request(double assistance, std::int64_t by_user);
  // The tick: the change written since `seen` (which it then updates), or nothing.
  std::optional<Change> take(std::uint64_t& seen) const;

 private:
  std::atomic<std::uint64_t> word_{0};
  std::atomic<std::uint64_t> count_{0};
};

}  // namespace bead::engine
