#pragma once

#include <algorithm>

namespace bead::engine {

// The force limits, each in one place (docs/api.md "Device", "Plans"):
// The hardware's own limit, not a setting: RobotConfig's hardware_force_cap_n, and the most any
// force the device file names may be (the arm's breakaway threshold).
inline constexpr double kHardwareForceCapN = 250.0;
// The most therapy asks of the device: the ceiling of the device file's force_cap_n (and
// RobotConfig's default) and of a plan's and an exercise's force_cap_n (and their defaults).
inline constexpr double kMaxTherapyForceCapN = 100.0;
static_assert(kMaxTherapyForceCapN <= kHardwareForceCapN);

// HapticMaster-class cylindrical 3-DOF robot (docs/api.md "Device"). The base frame's origin is
// the workspace centre (x forward, away from the patient; y to the patient's right; z up). The
// vertical column axis stands radial_centre_m() (0.46 m) in front of it, at x = +radial_centre_m(),
// and the arm extends from the column toward -x, the patient. The end effector at radius r from
// the column axis, base rotation theta and height z is at
//   (radial_centre_m() - r cos(theta), r sin(theta), z)    (engine/device/workspace.hpp).
struct RobotConfig {
  double base_rotation_limit_rad = 0.5;  // +- about the vertical axis
  double vertical_travel_m = 0.2;        // +- from the centre
  double radial_min_m = 0.28;
  double radial_max_m = 0.64;
  double virtual_mass_kg = 2.0;  // admittance mass carried by the end-effector body
  // Admittance damping applied to the end effector. The real device feels light: a few N s/m
  // resists a 0.5 m/s reach by only ~2.5 N (below the limp-arm coupling forces), yet a released
  // end effector still comes to rest (time constant m/b = 0.4 s) instead of coasting into a stop.
  double virtual_damping_ns_per_m = 5.0;
  // Disabled (the safe state after a stop or an e-stop): no commanded force, and the brakes
  // hold the end effector like a stiff damper (time constant (m + arm) / b of ~20 ms).
  double brake_damping_ns_per_m = 300.0;
  double hardware_force_cap_n = kHardwareForceCapN;  // the hardware's own limit, not a setting
  // The device's caps (the device file's force_cap_n and speed_cap_m_per_s); a session's
  // exercises may set lower force caps.
  double force_cap_n = kMaxTherapyForceCapN;
  double speed_cap_m_per_s = 1.0;

  double radial_centre_m() const { return 0.5 * (radial_min_m + radial_max_m); }
  // What the device holds every command to.
  double device_force_cap_n() const { return std::min(force_cap_n, hardware_force_cap_n); }
};

}  // namespace bead::engine
