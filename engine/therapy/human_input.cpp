#include "engine/therapy/human_input.hpp"

namespace bead::engine {

bool HumanInput::write(const Eigen::Vector3d& force_n, std::int64_t seq, std::uint64_t at_tick) {
  if (writing_.exchange(true, std::memory_order_acquire)) return false;
  const std::uint32_t v = version_.load(std::memory_order_relaxed);
  version_.store(v + 1, std::memory_order_relaxed);
  std::atomic_thread_fence(std::memory_order_release);
  fx_.store(force_n.x(), std::memory_order_relaxed);
  fy_.store(force_n.y(), std::memory_order_relaxed);
  fz_.store(force_n.z(), std::memory_order_relaxed);
  seq_.store(seq, std::memory_order_relaxed);
  at_tick_.store(at_tick, std::memory_order_relaxed);
  written_.store(true, std::memory_order_relaxed);
  version_.store(v + 2, std::memory_order_release);
  writing_.store(false, std::memory_order_release);
  return true;
}

void HumanInput::connect() {
  connects_.fetch_add(1, std::memory_order_acq_rel);
}

void HumanInput::disconnect() {
  disconnects_.fetch_add(1, std::memory_order_acq_rel);
}

void HumanInput::read(Reading& last) const {
  const std::uint32_t before = version_.load(std::memory_order_acquire);
  if (before % 2 != 0) return;
  Reading now;
  now.force_n = {fx_.load(std::memory_order_relaxed), fy_.load(std::memory_order_relaxed),
                 fz_.load(std::memory_order_relaxed)};
  now.seq = seq_.load(std::memory_order_relaxed);
  now.at_tick = at_tick_.load(std::memory_order_relaxed);
  now.written = written_.load(std::memory_order_relaxed);
  std::atomic_thread_fence(std::memory_order_acquire);
  if (version_.load(std::memory_order_relaxed) != before) return;
  last = now;
}

}  // namespace bead::engine
