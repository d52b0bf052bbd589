#pragma once

namespace bead::engine {

// HapticMaster-class cylindrical 3-DOF robot (DESIGN.md "Device"). The base frame's origin is
// the workspace centre; the column axis stands at radial_centre_m() behind it along -x... see
// simulated_haptic_master.cpp for the exact geometry.
struct RobotConfig {
  double base_rotation_limit_rad = 0.5;   // +- about the vertical axis
  double vertical_travel_m = 0.2;         // +- from the centre
  double radial_min_m = 0.28;
  double radial_max_m = 0.64;
  double virtual_mass_kg = 2.0;           // admittance mass carried by the end-effector body
  double virtual_damping_ns_per_m = 2.0;  // admittance damping applied to the end effector
  double hardware_force_cap_n = 250.0;
  double force_cap_n = 100.0;             // default device cap; a session may set it lower
  double speed_cap_m_per_s = 1.0;

  double radial_centre_m() const { return 0.5 * (radial_min_m + radial_max_m); }
};

}  // namespace bead::engine
