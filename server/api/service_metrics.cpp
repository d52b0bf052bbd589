// SessionService::metrics(): the service's side of GET /metrics (server/api/metrics_route.cpp).
#include <map>

#include "server/api/session_service.hpp"

namespace bead::server {

std::size_t SessionService::realtime_workers() const {
  return runner_ ? runner_->realtime_workers() : 0;
}

ServiceMetrics SessionService::metrics() {
  ServiceMetrics m;
  std::map<std::string, std::int64_t, std::less<>> by_state;
  for (int i = 0; i <= static_cast<int>(engine::SessionState::interrupted); ++i)
    by_state.emplace(std::string(to_string(static_cast<engine::SessionState>(i))), 0);
  auto counts = store_.with([](db::Store& store) { return store.count_sessions_by_state(); });
  if (counts) {
    for (const auto& [state, n] : *counts) by_state[state] = n;
  } else {
    m.sessions_by_state_ok = false;
  }
  m.sessions_by_state.assign(by_state.begin(), by_state.end());

  std::vector<std::pair<std::int64_t, std::shared_ptr<engine::Session>>> sessions;
  {
    std::lock_guard lock(live_mutex_);
    for (const auto& [id, entry] : live_) sessions.emplace_back(id, entry->session);
    if (runner_) m.workers = runner_->stats();
    if (writer_) {
      m.writer_queued_samples = writer_->queued_samples();
      m.writer = writer_->stats();
      if (const auto waited = writer_->uncommitted_for())
        m.uncommitted_seconds = std::chrono::duration<double>(*waited).count();
    }
  }
  for (const auto& [id, session] : sessions) {
    m.ring_overflow_samples += session->sample_overflows();
    if (session->finished()) continue;
    m.live.push_back(LiveSessionMetrics{
        id, session->config().pacing == engine::Pacing::fast ? "fast" : "realtime",
        std::string(to_string(session->state())), session->timing().snapshot(),
        session->sample_overflows()});
  }
  m.websocket_clients = hub_.open_connections();
  m.frames_sent = hub_.frames_sent();
  m.frames_dropped = hub_.frames_dropped();
  m.estop_latency = estop_latency_.snapshot();
  m.storage_degraded = storage_degraded_.load();
  m.storage_faults = storage_faults_.load();
  return m;
}

}  // namespace bead::server
