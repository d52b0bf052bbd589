// What SessionService::metrics() reports for GET /metrics (server/api/metrics_route.hpp): the
// sessions in the database by state, the control workers and the sessions on them, the
// WebSocket hub, the telemetry writer and the e-stop latencies.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "db/recording_writer.hpp"
#include "engine/core/latency_histogram.hpp"
#include "engine/therapy/session_runner.hpp"
#include "engine/therapy/tick_timing.hpp"

namespace bead::server {

struct LiveSessionMetrics {
  std::int64_t id = 0;
  std::string pacing;  // "realtime" | "fast"
  std::string state;
  engine::TickTiming::Snapshot timing;
  std::uint64_t ring_overflow_samples = 0;  // samples the tick could not put in its ring
};

struct ServiceMetrics {
  // Every state a session can be in, with how many the database holds (0 included).
  std::vector<std::pair<std::string, std::int64_t>> sessions_by_state;
  bool sessions_by_state_ok = true;  // false: the database could not be read
  std::vector<engine::WorkerStats> workers;
  std::vector<LiveSessionMetrics> live;     // sessions on a control worker now
  std::uint64_t ring_overflow_samples = 0;  // of every session started in this process
  std::size_t websocket_clients = 0;
  std::uint64_t frames_sent = 0;
  std::uint64_t frames_dropped = 0;
  std::size_t writer_queued_samples = 0;
  db::RecorderStats writer;
  std::uint64_t audit_dropped = 0;
  engine::LatencyHistogram::Snapshot estop_latency;
  bool storage_degraded = false;     // telemetry could not be stored for too long
  std::uint64_t storage_faults = 0;  // times it became so since the start
  double uncommitted_seconds = 0.0;  // how long the writer's oldest batch has waited
};

}  // namespace bead::server
