#include "server/json/analysis_json.hpp"

#include <gtest/gtest.h>

namespace bead::server {
namespace {

TEST(AnalysisJson, NamesOptionalsAndTheFlatCsv) {
  engine::MovementMetrics m;
  m.onset_s = 0.25;
  m.speed_peaks = 2;
  m.pmv.position = Eigen::Vector3d(0.1, 0.2, 0.3);
  m.endpoint_error_m = 0.004;
  m.min_jerk_fit.adequate = true;
  const nlohmann::json j = metrics_to_json(m);
  EXPECT_EQ(j["onset_s"], 0.25);
  EXPECT_TRUE(j["reaction_time_s"].is_null());
  EXPECT_EQ(j["endpoint_error_m"], 0.004);
  EXPECT_EQ(j["pmv"]["position"], nlohmann::json::parse("[0.1, 0.2, 0.3]"));
  EXPECT_EQ(j["min_jerk_fit"]["adequate"], true);
  EXPECT_EQ(j["analysis_version"], engine::kAnalysisVersion);
  const std::string csv = metrics_to_csv(m);
  const std::string header = csv.substr(0, csv.find('\n'));
  const std::string row = csv.substr(csv.find('\n') + 1);
  EXPECT_NE(header.find("pmv_position"), std::string::npos);
  EXPECT_NE(header.find("min_jerk_fit_adequate"), std::string::npos);
  EXPECT_EQ(std::count(header.begin(), header.end(), ','), std::count(row.begin(), row.end(), ','));
  EXPECT_NE(row.find("0.1;0.2;0.3"), std::string::npos);
}

}  // namespace
}  // namespace bead::server
