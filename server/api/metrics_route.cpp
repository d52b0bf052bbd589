#include "server/api/metrics_route.hpp"

#include "server/api/prometheus_text.hpp"
#include "server/api/session_service.hpp"

namespace bead::server {

namespace {

std::string worker_name(const engine::WorkerStats& w) {
  return std::to_string(w.index);
}

std::string pacing_name(engine::Pacing p) {
  return p == engine::Pacing::fast ? "fast" : "realtime";
}

}  // namespace

std::string render_metrics(const ServiceMetrics& m, const HttpMetrics* http) {
  PrometheusText out;
  using Labels = PrometheusText::Labels;

  out.family("bead_ticks_total", "counter",
             "Control ticks run, by control worker (every session's ticks).");
  for (const auto& w : m.workers)
    out.sample("bead_ticks_total", {{"worker", worker_name(w)}, {"pacing", pacing_name(w.pacing)}},
               w.timing.ticks);
  out.family("bead_deadline_misses_total", "counter",
             "Realtime ticks that ended after their period, and periods a stalled worker skipped, "
             "by control worker.");
  for (const auto& w : m.workers)
    if (w.pacing == engine::Pacing::realtime)
      out.sample("bead_deadline_misses_total", {{"worker", worker_name(w)}},
                 w.timing.deadline_misses);
  out.family("bead_tick_duration_seconds", "histogram",
             "Time one session's tick took, by control worker.");
  for (const auto& w : m.workers)
    out.histogram("bead_tick_duration_seconds",
                  {{"worker", worker_name(w)}, {"pacing", pacing_name(w.pacing)}},
                  w.timing.duration);
  out.family("bead_tick_lateness_seconds", "histogram",
             "How late each realtime tick started after its period was due, by control worker.");
  for (const auto& w : m.workers)
    if (w.pacing == engine::Pacing::realtime)
      out.histogram("bead_tick_lateness_seconds", {{"worker", worker_name(w)}}, w.timing.lateness);
  out.family("bead_worker_wake_lateness_seconds", "histogram",
             "How late a realtime control worker woke for each period it slept until, by "
             "control worker.");
  for (const auto& w : m.workers)
    if (w.pacing == engine::Pacing::realtime)
      out.histogram("bead_worker_wake_lateness_seconds", {{"worker", worker_name(w)}},
                    w.wake_lateness);
  out.family("bead_worker_covered_ticks_total", "counter",
             "Ticks of a peer's sessions that a realtime control worker ran because the peer "
             "had not finished the period in time (in bead_ticks_total too), by control worker.");
  for (const auto& w : m.workers)
    if (w.pacing == engine::Pacing::realtime)
      out.sample("bead_worker_covered_ticks_total", {{"worker", worker_name(w)}}, w.covered_ticks);
  out.family("bead_control_worker_sessions", "gauge", "Sessions a control worker owns now.");
  for (const auto& w : m.workers)
    out.sample("bead_control_worker_sessions",
               {{"worker", worker_name(w)}, {"pacing", pacing_name(w.pacing)}},
               static_cast<std::uint64_t>(w.sessions));
  out.family("bead_control_worker_realtime_priority", "gauge",
             "1 when the worker runs under SCHED_FIFO.");
  for (const auto& w : m.workers)
    if (w.pacing == engine::Pacing::realtime)
      out.sample("bead_control_worker_realtime_priority", {{"worker", worker_name(w)}},
                 static_cast<std::uint64_t>(w.realtime_priority ? 1 : 0));

  // Per session on a worker now (the series go when the session ends).
  out.family("bead_session_ticks_total", "counter", "Ticks of a session on a control worker now.");
  for (const auto& s : m.live)
    out.sample("bead_session_ticks_total",
               {{"session", std::to_string(s.id)}, {"pacing", s.pacing}}, s.timing.ticks);
  out.family("bead_session_deadline_misses_total", "counter",
             "Deadline misses of a realtime session on a control worker now.");
  for (const auto& s : m.live)
    if (s.pacing == "realtime")
      out.sample("bead_session_deadline_misses_total", {{"session", std::to_string(s.id)}},
                 s.timing.deadline_misses);
  out.family("bead_session_tick_lateness_seconds", "summary",
             "Lateness of a realtime session's ticks: median, 99th percentile and maximum "
             "(quantile 1), each at most a third above the true value.");
  for (const auto& s : m.live)
    if (s.pacing == "realtime")
      out.duration_summary("bead_session_tick_lateness_seconds",
                           {{"session", std::to_string(s.id)}}, s.timing.lateness);

  out.family("bead_sessions", "gauge", "Sessions in the database, by state.");
  for (const auto& [state, n] : m.sessions_by_state)
    out.sample("bead_sessions", {{"state", state}}, static_cast<std::uint64_t>(n));
  out.family("bead_sessions_live", "gauge", "Sessions on a control worker now.");
  out.sample("bead_sessions_live", Labels{}, static_cast<std::uint64_t>(m.live.size()));

  out.family("bead_estop_latency_seconds", "summary",
             "From an e-stop request's arrival to the tick that honoured it (the first without a "
             "commanded force), over the sessions ended by an e-stop since the start.");
  out.duration_summary("bead_estop_latency_seconds", Labels{}, m.estop_latency);

  out.family("bead_telemetry_ring_overflow_samples_total", "counter",
             "Samples a tick could not put in its session's ring (the pump fell behind).");
  out.sample("bead_telemetry_ring_overflow_samples_total", Labels{}, m.ring_overflow_samples);

  out.family("bead_websocket_clients", "gauge", "Open WebSocket connections (live views).");
  out.sample("bead_websocket_clients", Labels{}, static_cast<std::uint64_t>(m.websocket_clients));
  out.family("bead_websocket_frames_sent_total", "counter", "WebSocket frames written to clients.");
  out.sample("bead_websocket_frames_sent_total", Labels{}, m.frames_sent);
  out.family("bead_websocket_frames_dropped_total", "counter",
             "Telemetry frames dropped for clients that read too slowly.");
  out.sample("bead_websocket_frames_dropped_total", Labels{}, m.frames_dropped);

  out.family("bead_writer_queue_samples", "gauge",
             "Samples submitted to the database writer and not yet committed.");
  out.sample("bead_writer_queue_samples", Labels{},
             static_cast<std::uint64_t>(m.writer_queued_samples));
  out.family("bead_writer_overflow_samples_total", "counter",
             "Samples the database writer refused because its queue was full.");
  out.sample("bead_writer_overflow_samples_total", Labels{}, m.writer.overflow_samples);
  out.family("bead_writer_committed_samples_total", "counter",
             "Samples committed to the database.");
  out.sample("bead_writer_committed_samples_total", Labels{}, m.writer.committed_samples);
  out.family("bead_writer_batches_total", "counter", "Writer transactions, by outcome.");
  out.sample("bead_writer_batches_total", {{"outcome", "committed"}}, m.writer.committed_batches);
  out.sample("bead_writer_batches_total", {{"outcome", "failed"}}, m.writer.failed_batches);

  out.family("bead_storage_degraded", "gauge",
             "1 while telemetry cannot be stored for longer than the bound (GET /healthz says "
             "degraded, running sessions were stopped).");
  out.sample("bead_storage_degraded", Labels{}, std::uint64_t{m.storage_degraded ? 1u : 0u});
  out.family("bead_storage_faults_total", "counter",
             "Times telemetry could not be stored for longer than the bound.");
  out.sample("bead_storage_faults_total", Labels{}, m.storage_faults);
  out.family("bead_writer_uncommitted_seconds", "gauge",
             "How long the oldest telemetry the writer holds has waited to be committed.");
  out.sample("bead_writer_uncommitted_seconds", Labels{}, m.uncommitted_seconds);

  if (http != nullptr) {
    out.family("bead_http_requests_total", "counter",
               "HTTP requests answered, by method, route pattern and status (WebSocket upgrades: "
               "GET of their pattern, 101 when accepted).");
    for (const auto& row : http->rows())
      out.sample(
          "bead_http_requests_total",
          {{"method", row.method}, {"route", row.route}, {"status", std::to_string(row.status)}},
          row.count);
    out.family("bead_http_connections_refused_total", "counter",
               "Connections closed at once: their client address had "
               "--max-connections-per-client open already.");
    out.sample("bead_http_connections_refused_total", Labels{}, http->connections_refused());
  }
  return out.text();
}

void add_metrics_route(Router& router, MetricsSources sources) {
  router.add(http::verb::get, "/metrics", [sources](const RequestContext&) -> Reply {
    Response res{http::status::ok, 11};
    res.set(http::field::content_type, kPrometheusContentType);
    res.set(http::field::cache_control, "no-store");
    res.body() = render_metrics(sources.service->metrics(), sources.http);
    return res;
  });
}

}  // namespace bead::server
