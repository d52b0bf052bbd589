#include "server/api/metrics_route.hpp"

#include <gtest/gtest.h>

#include <string>

namespace bead::server {
namespace {

bool has_line(const std::string& text, const std::string& line) {
  return text.find("\n" + line + "\n") != std::string::npos || text.rfind(line + "\n", 0) == 0;
}

ServiceMetrics example() {
  ServiceMetrics m;
  m.sessions_by_state = {{"aborted", 1}, {"created", 0}, {"running", 3}};
  engine::WorkerStats rt;
  rt.index = 0;
  rt.sessions = 3;
  engine::TickTiming timing;
  timing.record(20'000, 5'000, false);
  timing.record(1'500'000, 6'000, true);
  rt.timing = timing.snapshot();
  engine::LatencyHistogram wake;
  wake.record(20'000);
  rt.wake_lateness = wake.snapshot();
  rt.covered_ticks = 12;
  engine::WorkerStats fast;
  fast.index = 1;
  fast.pacing = engine::Pacing::fast;
  m.workers = {rt, fast};
  m.live.push_back(LiveSessionMetrics{7, "realtime", "running", timing.snapshot(), 0});
  m.websocket_clients = 2;
  m.frames_sent = 500;
  m.frames_dropped = 3;
  m.writer_queued_samples = 100;
  m.writer.overflow_samples = 4;
  return m;
}

TEST(MetricsRoute, RendersEveryFamilyTheIssueNames) {
  HttpMetrics http;
  http.record("GET", "/api/patients/{id}", 200);
  const std::string t = render_metrics(example(), &http);
  for (const char* family :
       {"bead_ticks_total counter", "bead_deadline_misses_total counter",
        "bead_tick_duration_seconds histogram", "bead_tick_lateness_seconds histogram",
        "bead_sessions gauge", "bead_websocket_clients gauge",
        "bead_websocket_frames_sent_total counter", "bead_websocket_frames_dropped_total counter",
        "bead_writer_queue_samples gauge", "bead_writer_overflow_samples_total counter",
        "bead_http_requests_total counter", "bead_estop_latency_seconds summary",
        "bead_session_tick_lateness_seconds summary", "bead_worker_wake_lateness_seconds histogram",
        "bead_worker_covered_ticks_total counter"})
    EXPECT_TRUE(has_line(t, std::string("# TYPE ") + family)) << family;
  EXPECT_TRUE(has_line(t, "bead_ticks_total{worker=\"0\",pacing=\"realtime\"} 2"));
  EXPECT_TRUE(has_line(t, "bead_deadline_misses_total{worker=\"0\"} 1"));
  EXPECT_TRUE(has_line(t, "bead_tick_lateness_seconds_count{worker=\"0\"} 2"));
  EXPECT_TRUE(has_line(t, "bead_worker_wake_lateness_seconds_count{worker=\"0\"} 1"));
  EXPECT_EQ(t.find("bead_worker_wake_lateness_seconds_count{worker=\"1\"}"), std::string::npos);
  EXPECT_TRUE(has_line(t, "bead_worker_covered_ticks_total{worker=\"0\"} 12"));
  EXPECT_EQ(t.find("bead_worker_covered_ticks_total{worker=\"1\"}"), std::string::npos);
  EXPECT_TRUE(has_line(t, "bead_sessions{state=\"running\"} 3"));
  EXPECT_TRUE(has_line(t, "bead_sessions{state=\"created\"} 0"));
  EXPECT_TRUE(has_line(t, "bead_session_deadline_misses_total{session=\"7\"} 1"));
  EXPECT_TRUE(
      has_line(t, "bead_session_tick_lateness_seconds{session=\"7\",quantile=\"1\"} 0.0015"));
  EXPECT_TRUE(has_line(t, "bead_websocket_clients 2"));
  EXPECT_TRUE(has_line(t, "bead_websocket_frames_dropped_total 3"));
  EXPECT_TRUE(has_line(t, "bead_writer_queue_samples 100"));
  EXPECT_TRUE(has_line(t, "bead_writer_overflow_samples_total 4"));
  EXPECT_TRUE(has_line(
      t, "bead_http_requests_total{method=\"GET\",route=\"/api/patients/{id}\",status=\"200\"} 1"));
  // The fast worker has no lateness and no misses.
  EXPECT_EQ(t.find("bead_deadline_misses_total{worker=\"1\"}"), std::string::npos);
  EXPECT_TRUE(has_line(t, "bead_ticks_total{worker=\"1\",pacing=\"fast\"} 0"));
  // Every line is a comment or `name{labels} value`.
  std::size_t start = 0;
  while (start < t.size()) {
    const auto end = t.find('\n', start);
    ASSERT_NE(end, std::string::npos);
    const std::string line = t.substr(start, end - start);
    EXPECT_TRUE(line.rfind("# ", 0) == 0 || line.rfind("bead_", 0) == 0) << line;
    EXPECT_NE(line.find(' '), std::string::npos) << line;
    start = end + 1;
  }
}

}  // namespace
}  // namespace bead::server
