#pragma once

#include <Eigen/Core>
#include <atomic>
#include <cstdint>

namespace bead::engine {

// The force a person at a patient screen applies to the simulated patient's hand, on its way
// from the screen's socket to the tick (docs/api.md "Patient screens"). One writer at a time
// (a second one's frame is dropped, never waited for) and one reader, the tick; neither
// waits: a seqlock of relaxed atomics, and a read that overlaps a write keeps the last good
// value. `at_tick` is the session's tick count when the frame arrived, so that the tick tells
// a stale input from a fresh one in its own time.
class HumanInput {
 public:
  // The input socket. write(): false when another writer held the slot (the frame is
  // dropped). connect() and disconnect() count the socket's openings and ends (the tick makes
  // them session events, and applies no force while none is connected).
  // `seq` is the screen's frame number, carried to the samples of the ticks that apply it.
  bool write(const Eigen::Vector3d& force_n, std::int64_t seq, std::uint64_t at_tick);
  void connect();
  void disconnect();

  // The tick.
  struct Reading {
    Eigen::Vector3d force_n = Eigen::Vector3d::Zero();
    std::int64_t seq = -1;
    std::uint64_t at_tick = 0;
    bool written = false;  // false before the first write
  };
  // The last complete write (`last` is kept when a write overlaps the read).
  void read(Reading& last) const;
  std::uint32_t connects() const { return connects_.load(std::memory_order_acquire); }
  std::uint32_t disconnects() const { return disconnects_.load(std::memory_order_acquire); }
  bool connected() const { return connects() > disconnects(); }

 private:
  std::atomic<bool> writing_{false};
  std::atomic<std::uint32_t> version_{0};  // odd while a write is in progress
  std::atomic<double> fx_{0.0}, fy_{0.0}, fz_{0.0};
  std::atomic<std::int64_t> seq_{-1};
  std::atomic<std::uint64_t> at_tick_{0};
  std::atomic<bool> written_{false};
  std::atomic<std::uint32_t> connects_{0};
  std::atomic<std::uint32_t> disconnects_{0};
};

}  // namespace bead::engine
