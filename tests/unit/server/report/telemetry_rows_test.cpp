#include "server/report/telemetry_rows.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <nlohmann/json.hpp>

namespace bead::server {
namespace {

engine::Sample sample() {
  engine::Sample s;
  s.t_s = 0.001;
  s.hand_position = {0.1, -0.2, 1.0 / 3.0};
  s.hand_velocity = {1, 2, 3};
  s.interaction_force = {-1.5, 0, 2};
  s.bead_position = {0.1, 0, 0};
  s.command_force = {0, 0, std::numeric_limits<double>::quiet_NaN()};
  s.trial_index = 4;
  s.state = engine::SessionState::paused;
  s.safety_flags = 5;
  return s;
}

TEST(TelemetryRows, HeaderNamesEveryColumnWithItsUnit) {
  EXPECT_EQ(telemetry_csv_header(),
            "t_s,x_m,y_m,z_m,vx_m_per_s,vy_m_per_s,vz_m_per_s,fx_n,fy_n,fz_n,bead_x_m,bead_y_m,"
            "bead_z_m,cmd_fx_n,cmd_fy_n,cmd_fz_n,trial_index,state,safety_flags\n");
}

TEST(TelemetryRows, CsvAndJsonRowsCarryTheSameValues) {
  std::string csv;
  append_telemetry_csv_row(csv, sample());
  EXPECT_EQ(csv, "0.001,0.1,-0.2,0.3333333333333333,1,2,3,-1.5,0,2,0.1,0,0,0,0,,4,paused,5\n");
  std::string row;
  append_telemetry_json_row(row, sample());
  const auto parsed = nlohmann::json::parse(row);
  ASSERT_EQ(parsed.size(), telemetry_columns().size());
  EXPECT_EQ(parsed[3].get<double>(), 1.0 / 3.0);
  EXPECT_TRUE(parsed[15].is_null());
  EXPECT_EQ(parsed[17], "paused");
  EXPECT_EQ(parsed[18], 5);
}

}  // namespace
}  // namespace bead::server
