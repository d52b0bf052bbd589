#include "server/api/prometheus_text.hpp"

#include <gtest/gtest.h>

#include <string>

namespace bead::server {
namespace {

TEST(PrometheusText, FamiliesAndSamplesInTheTextFormat) {
  PrometheusText out;
  out.family("bead_things_total", "counter", "Things.\nCounted.");
  out.sample("bead_things_total", {{"route", "/api/x/{id}"}, {"status", "200"}}, std::uint64_t{42});
  out.sample("bead_ratio", {}, 0.25);
  out.sample("bead_label", {{"v", "a\"b\\c\nd"}}, std::uint64_t{1});
  EXPECT_EQ(out.text(),
            "# HELP bead_things_total Things. Counted.\n"
            "# TYPE bead_things_total counter\n"
            "bead_things_total{route=\"/api/x/{id}\",status=\"200\"} 42\n"
            "bead_ratio 0.25\n"
            "bead_label{v=\"a\\\"b\\\\c\\nd\"} 1\n");
}

TEST(PrometheusText, SecondsArePlainDecimals) {
  EXPECT_EQ(PrometheusText::seconds_text(5'000), "0.000005");
  EXPECT_EQ(PrometheusText::seconds_text(1'200), "0.0000012");
  EXPECT_EQ(PrometheusText::seconds_text(2'500'000'000), "2.5");
  EXPECT_EQ(PrometheusText::seconds_text(10'000'000'000), "10");
  EXPECT_EQ(PrometheusText::seconds_text(0), "0");
}

TEST(PrometheusText, AHistogramHasEveryBucketCumulativeThenInfSumAndCount) {
  engine::LatencyHistogram h;
  h.record(40'000);
  h.record(40'000);
  h.record(3'000'000);
  h.record(20'000'000'000);  // above the last bound
  PrometheusText out;
  out.histogram("bead_tick_lateness_seconds", {{"worker", "0"}}, h.snapshot());
  const std::string& t = out.text();
  EXPECT_NE(t.find("bead_tick_lateness_seconds_bucket{worker=\"0\",le=\"0.000001\"} 0\n"),
            std::string::npos);
  EXPECT_NE(t.find("bead_tick_lateness_seconds_bucket{worker=\"0\",le=\"0.00004\"} 2\n"),
            std::string::npos);
  EXPECT_NE(t.find("bead_tick_lateness_seconds_bucket{worker=\"0\",le=\"0.003\"} 3\n"),
            std::string::npos);
  EXPECT_NE(t.find("bead_tick_lateness_seconds_bucket{worker=\"0\",le=\"10\"} 3\n"),
            std::string::npos);
  EXPECT_NE(t.find("bead_tick_lateness_seconds_bucket{worker=\"0\",le=\"+Inf\"} 4\n"),
            std::string::npos);
  EXPECT_NE(t.find("bead_tick_lateness_seconds_sum{worker=\"0\"} 20.00308\n"), std::string::npos)
      << t;
  EXPECT_NE(t.find("bead_tick_lateness_seconds_count{worker=\"0\"} 4\n"), std::string::npos);
  std::size_t buckets = 0;
  for (std::size_t at = t.find("_bucket{"); at != std::string::npos;
       at = t.find("_bucket{", at + 1))
    ++buckets;
  EXPECT_EQ(buckets, engine::LatencyHistogram::kBounds + 1);
}

TEST(PrometheusText, ADurationSummaryHasMedianP99AndMaximum) {
  engine::LatencyHistogram h;
  for (int i = 0; i < 99; ++i) h.record(10'000);
  h.record(1'500'000);
  PrometheusText out;
  out.duration_summary("bead_estop_latency_seconds", {}, h.snapshot());
  EXPECT_EQ(out.text(),
            "bead_estop_latency_seconds{quantile=\"0.5\"} 1e-05\n"
            "bead_estop_latency_seconds{quantile=\"0.99\"} 1e-05\n"
            "bead_estop_latency_seconds{quantile=\"1\"} 0.0015\n"
            "bead_estop_latency_seconds_sum 0.00249\n"
            "bead_estop_latency_seconds_count 100\n");
}

}  // namespace
}  // namespace bead::server
