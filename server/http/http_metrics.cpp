#include "server/http/http_metrics.hpp"

namespace bead::server {

void HttpMetrics::record(std::string_view method, std::string_view route, int status) {
  Key key{std::string(method), std::string(route), status};
  std::lock_guard lock(mutex_);
  ++counts_[std::move(key)];
}

std::vector<HttpMetrics::Row> HttpMetrics::rows() const {
  std::lock_guard lock(mutex_);
  std::vector<Row> rows;
  rows.reserve(counts_.size());
  for (const auto& [key, count] : counts_)
    rows.push_back(Row{std::get<0>(key), std::get<1>(key), std::get<2>(key), count});
  return rows;
}

}  // namespace bead::server
