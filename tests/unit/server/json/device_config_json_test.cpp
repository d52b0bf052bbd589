#include "server/json/device_config_json.hpp"

#include <gtest/gtest.h>

#include "engine/control/safety_limits.hpp"

namespace bead::server {
namespace {

using nlohmann::json;

engine::Error device_error(const std::string& text) {
  engine::SessionConfig config;
  const engine::SessionConfig before = config;
  auto status = device_config_from_json(json::parse(text), "device", config);
  EXPECT_FALSE(status.ok()) << text;
  // A refused file changes nothing.
  EXPECT_EQ(config.robot.virtual_mass_kg, before.robot.virtual_mass_kg);
  EXPECT_EQ(config.control_rate_hz, before.control_rate_hz);
  return status.ok() ? engine::Error{} : status.error();
}

TEST(DeviceConfigJson, AnEmptyObjectKeepsTheDefaultsAndEveryFieldRoundTrips) {
  engine::SessionConfig config;
  ASSERT_TRUE(device_config_from_json(json::object(), "device", config).ok());
  EXPECT_DOUBLE_EQ(config.control_rate_hz, 1000.0);
  EXPECT_DOUBLE_EQ(config.robot.force_cap_n, 100.0);
  const json in = json::parse(R"({"control_rate_hz": 2500, "virtual_mass_kg": 3,
      "virtual_damping_ns_per_m": 8, "force_cap_n": 80, "speed_cap_m_per_s": 0.5,
      "arm": {"upper_arm_mass_kg": 2.2, "forearm_mass_kg": 1.4, "upper_arm_length_m": 0.32,
              "forearm_length_m": 0.3, "breakaway_force_n": 50, "attached": true}})");
  ASSERT_TRUE(device_config_from_json(in, "device", config).ok());
  EXPECT_DOUBLE_EQ(config.robot.virtual_mass_kg, 3.0);
  const engine::SafetyLimits limits = engine::device_safety_limits(config.robot);
  EXPECT_DOUBLE_EQ(limits.force_cap_n, 80.0);
  EXPECT_DOUBLE_EQ(limits.speed_cap_m_per_s, 0.5);
  EXPECT_EQ(device_config_to_json(config), in);
}

TEST(DeviceConfigJson, OutOfRangeValuesAreRefusedNamingTheField) {
  EXPECT_EQ(device_error(R"({"virtual_mass_kg": -2})").field, "device.virtual_mass_kg");
  EXPECT_EQ(device_error(R"({"control_rate_hz": 10000})").field, "device.control_rate_hz");
  EXPECT_EQ(device_error(R"({"force_cap_n": 300})").field, "device.force_cap_n");
  EXPECT_EQ(device_error(R"({"force_cap_n": 150})").field, "device.force_cap_n");
  EXPECT_EQ(device_error(R"({"arm": {"forearm_mass_kg": -1}})").field,
            "device.arm.forearm_mass_kg");
  EXPECT_EQ(device_error(R"({"mass": 2})").field, "device.mass");
  const engine::Error above =
      device_error(R"({"force_cap_n": 40, "arm": {"breakaway_force_n": 60}})");
  EXPECT_EQ(above.field, "device.arm.breakaway_force_n");
  EXPECT_NE(above.message.find("above the device force cap 40"), std::string::npos)
      << above.message;
}

}  // namespace
}  // namespace bead::server
