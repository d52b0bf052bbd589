// Writes the Prometheus text exposition format (version 0.0.4): for each metric family a
// "# HELP" and a "# TYPE" line, then its samples, one per line, `name{label="value",...} value`.
// Label values are escaped (\\, \", \n). Histograms of durations are written in seconds with
// every bucket of engine::LatencyHistogram (1 us .. 10 s, 11 per decade), +Inf, _sum and _count.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "engine/core/latency_histogram.hpp"

namespace bead::server {

inline constexpr std::string_view kPrometheusContentType =
    "text/plain; version=0.0.4; charset=utf-8";

class PrometheusText {
 public:
  using Labels = std::vector<std::pair<std::string, std::string>>;

  // type: "counter", "gauge", "histogram" or "summary".
  void family(std::string_view name, std::string_view type, std::string_view help);
  void sample(std::string_view name, const Labels& labels, double value);
  void sample(std::string_view name, const Labels& labels, std::uint64_t value);
  void histogram(std::string_view name, const Labels& labels,
                 const engine::LatencyHistogram::Snapshot& h);
  // A summary of durations: the 0.5 and 0.99 quantiles and the maximum (quantile="1"), in
  // seconds, with _sum and _count.
  void duration_summary(std::string_view name, const Labels& labels,
                        const engine::LatencyHistogram::Snapshot& h);

  const std::string& text() const { return text_; }

  // "0.000005" for 5000 ns: seconds as a plain decimal.
  static std::string seconds_text(std::int64_t ns);
  static std::string escape_label(std::string_view value);

 private:
  void line(std::string_view name, const Labels& labels, std::string_view value);
  std::string text_;
};

}  // namespace bead::server
