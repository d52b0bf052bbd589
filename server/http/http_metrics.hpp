// Counts the HTTP requests the server answers, by method, route and status, for /metrics. The
// route is the matched pattern ("/api/patients/{id}"), never the raw path, so the number of
// series is bounded: requests no route matched are counted as "static" (the dashboard's files,
// or their 404) or "unmatched" (an unknown path under /api or /ws), and WebSocket upgrades as
// method "GET" of their pattern with the status answered (101 when accepted). Thread-safe (one
// mutex; the io threads only, never the control tick). Also the connections the Listener refused
// for their client's connection cap.
#pragma once

#include <atomic>
#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <string_view>
#include <tuple>
#include <vector>

namespace bead::server {

class HttpMetrics {
 public:
  struct Row {
    std::string method;
    std::string route;
    int status = 0;
    std::uint64_t count = 0;
  };

  void record(std::string_view method, std::string_view route, int status);
  // Sorted by method, route and status.
  std::vector<Row> rows() const;

  void connection_refused() { refused_.fetch_add(1, std::memory_order_relaxed); }
  std::uint64_t connections_refused() const { return refused_.load(std::memory_order_relaxed); }

 private:
  using Key = std::tuple<std::string, std::string, int>;
  mutable std::mutex mutex_;
  std::map<Key, std::uint64_t, std::less<>> counts_;
  std::atomic<std::uint64_t> refused_{0};
};

}  // namespace bead::server
