#pragma once

#include <atomic>
#include <cstdint>

namespace bead::engine {

// Which control period a realtime session was last ticked for, and whether a worker is ticking
// it now. A session's own worker and, when that worker is late, a peer covering for it (see
// WorkerGroup) may both try to tick it in a period: the one that acquires the claim ticks it and
// the other passes it by, so no tick waits and none runs twice. The acquire and release order
// everything the holder did to the session before the next holder, whichever thread that is.
class PeriodClaim {
 public:
  bool try_acquire() { return !busy_.exchange(true, std::memory_order_acquire); }
  void release() { busy_.store(false, std::memory_order_release); }

  // The last period ticked (-1: none yet). Set by the holder only.
  std::int64_t last() const { return last_.load(std::memory_order_relaxed); }
  void set_last(std::int64_t period) { last_.store(period, std::memory_order_relaxed); }

 private:
  std::atomic<bool> busy_{false};
  std::atomic<std::int64_t> last_{-1};
};

}  // namespace bead::engine
