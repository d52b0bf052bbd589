#include "engine/therapy/session_runner.hpp"

#include <algorithm>
#include <thread>

namespace bead::engine {

SessionRunner::SessionRunner(SessionRunnerConfig config) {
  unsigned n = config.realtime_workers;
  // One per core: a worker sleeps for most of each period (a tick takes ~5 us), so the io
  // threads, the pump and the writer run between ticks. A realtime worker under SCHED_FIFO
  // that falls behind never sleeps; the kernel's RT throttling (95% by default) still leaves
  // the others a share.
  if (n == 0) n = std::max(1u, std::thread::hardware_concurrency());
  ControlWorkerConfig rt{Pacing::realtime, config.rate_hz};
  rt.spin_us = config.spin_us;
  rt.realtime_priority = config.realtime_priority;
  rt.cover_at = config.cover_at;
  group_ = std::make_unique<WorkerGroup>(n, WorkerGroup::period_of(config.rate_hz));
  for (unsigned i = 0; i < n; ++i)
    realtime_.push_back(std::make_unique<ControlWorker>(rt, group_.get()));
  fast_ = std::make_unique<ControlWorker>(ControlWorkerConfig{Pacing::fast, config.rate_hz});
}

SessionRunner::~SessionRunner() {
  group_->stop_all();
  fast_->stop();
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

std::vector<WorkerStats> SessionRunner::stats() const {
  std::vector<WorkerStats> out;
  auto add = [&](const ControlWorker& w) {
    out.push_back(WorkerStats{out.size(), w.pacing(), w.load(), w.periods(), w.realtime_priority(),
                              w.timing().snapshot(), w.wake_lateness(), w.covered_ticks()});
  };
  for (const auto& w : realtime_) add(*w);
  add(*fast_);
  return out;
}

}  // namespace bead::engine
