#include "engine/therapy/session_runner.hpp"

#include <algorithm>
#include <thread>

namespace bead::engine {

SessionRunner::SessionRunner(SessionRunnerConfig config) {
  unsigned n = config.realtime_workers;
  // Leave one core to the io threads, the pump and the writer: a realtime worker under
  // SCHED_FIFO that falls behind never sleeps, and the e-stop request must still get through.
  if (n == 0) n = std::max(1u, std::thread::hardware_concurrency() - 1);
  for (unsigned i = 0; i < n; ++i)
    realtime_.push_back(
        std::make_unique<ControlWorker>(ControlWorkerConfig{Pacing::realtime, config.rate_hz}));
  fast_ = std::make_unique<ControlWorker>(ControlWorkerConfig{Pacing::fast, config.rate_hz});
}

void SessionRunner::run(std::shared_ptr<Session> session) {
  if (session->config().pacing == Pacing::fast) {
    fast_->add(std::move(session));
    return;
  }
  auto least = std::min_element(realtime_.begin(), realtime_.end(),
                                [](const auto& a, const auto& b) { return a->load() < b->load(); });
  (*least)->add(std::move(session));
}

std::uint64_t SessionRunner::deadline_misses() const {
  std::uint64_t total = 0;
  for (const auto& w : realtime_) total += w->deadline_misses();
  return total;
}

std::uint64_t SessionRunner::periods() const {
  std::uint64_t total = 0;
  for (const auto& w : realtime_) total += w->periods();
  return total;
}

}  // namespace bead::engine
