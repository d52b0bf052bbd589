#include "server/json/device_config_json.hpp"

#include "engine/device/robot_config.hpp"
#include "server/json/json_input.hpp"
#include "server/json/json_reader.hpp"

namespace bead::server {
namespace {

constexpr double kMinRateHz = 100.0;
constexpr double kMaxRateHz = 2500.0;  // the HapticMaster's own loop rate

void read_arm(JsonReader& parent, engine::PatientArmConfig& arm) {
  if (!parent.ok() || !parent.has("arm")) return;
  JsonReader r(parent.object().at("arm"), parent.field("arm"));
  r.only({"upper_arm_mass_kg", "forearm_mass_kg", "upper_arm_length_m", "forearm_length_m",
          "breakaway_force_n", "attached"});
  arm.upper_arm_mass_kg = r.number("upper_arm_mass_kg", arm.upper_arm_mass_kg, 0.5, 6.0);
  arm.forearm_mass_kg = r.number("forearm_mass_kg", arm.forearm_mass_kg, 0.3, 4.0);
  arm.upper_arm_length_m = r.number("upper_arm_length_m", arm.upper_arm_length_m, 0.2, 0.45);
  arm.forearm_length_m = r.number("forearm_length_m", arm.forearm_length_m, 0.2, 0.5);
  arm.breakaway_force_n =
      r.number("breakaway_force_n", arm.breakaway_force_n, 5.0, engine::kHardwareForceCapN);
  arm.attached = r.boolean("attached", arm.attached);
  if (!r.ok()) parent.adopt(*r.error());
}

}  // namespace

engine::Status device_config_from_json(const nlohmann::json& j, const std::string& path,
                                       engine::SessionConfig& config) {
  JsonReader r(j, path);
  r.only({"control_rate_hz", "virtual_mass_kg", "virtual_damping_ns_per_m", "force_cap_n",
          "speed_cap_m_per_s", "arm"});
  engine::SessionConfig c = config;
  c.control_rate_hz = r.number("control_rate_hz", c.control_rate_hz, kMinRateHz, kMaxRateHz);
  c.robot.virtual_mass_kg = r.number("virtual_mass_kg", c.robot.virtual_mass_kg, 0.5, 20.0);
  c.robot.virtual_damping_ns_per_m =
      r.number("virtual_damping_ns_per_m", c.robot.virtual_damping_ns_per_m, 0.0, 200.0);
  // Therapy never asks for more than kMaxTherapyForceCapN (plans cap there too); the hardware's
  // own limit (kHardwareForceCapN) is a limit of the device itself, not a setting.
  c.robot.force_cap_n =
      r.number("force_cap_n", c.robot.force_cap_n, 1.0, engine::kMaxTherapyForceCapN);
  c.robot.speed_cap_m_per_s = r.number("speed_cap_m_per_s", c.robot.speed_cap_m_per_s, 0.05, 1.0);
  read_arm(r, c.arm);
  if (!r.ok()) return *r.error();
  // The orthosis must release before the robot could hold the arm at its full force.
  if (c.arm.breakaway_force_n > c.robot.force_cap_n) {
    const std::string f = r.field("arm") + ".breakaway_force_n";
    return engine::invalid(f, f + " " + nlohmann::json(c.arm.breakaway_force_n).dump() +
                                  " N is above the device force cap " +
                                  nlohmann::json(c.robot.force_cap_n).dump() +
                                  " N: the orthosis would never break away from the robot");
  }
  config = c;
  return engine::Ok{};
}

nlohmann::json device_config_to_json(const engine::SessionConfig& c) {
  return {{"control_rate_hz", c.control_rate_hz},
          {"virtual_mass_kg", c.robot.virtual_mass_kg},
          {"virtual_damping_ns_per_m", c.robot.virtual_damping_ns_per_m},
          {"force_cap_n", c.robot.force_cap_n},
          {"speed_cap_m_per_s", c.robot.speed_cap_m_per_s},
          {"arm",
           {{"upper_arm_mass_kg", c.arm.upper_arm_mass_kg},
            {"forearm_mass_kg", c.arm.forearm_mass_kg},
            {"upper_arm_length_m", c.arm.upper_arm_length_m},
            {"forearm_length_m", c.arm.forearm_length_m},
            {"breakaway_force_n", c.arm.breakaway_force_n},
            {"attached", c.arm.attached}}}};
}

engine::Status read_device_config(const std::string& file, engine::SessionConfig& config) {
  if (file.empty()) return engine::Ok{};
  auto j = read_json_input(file, "device");
  if (!j) return j.error();
  return device_config_from_json(*j, "device", config);
}

}  // namespace bead::server
