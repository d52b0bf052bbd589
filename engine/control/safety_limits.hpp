#pragma once

#include <Eigen/Core>

#include "engine/device/device_state.hpp"
#include "engine/device/robot_config.hpp"

namespace bead::engine {

// What one command is held to. Zero caps let nothing through.
struct SafetyLimits {
  double force_cap_n = 0.0;
  double speed_cap_m_per_s = 0.0;
  double speed_brake_ns_per_m = 200.0;  // extra damping applied while above the speed cap
};

// The device's own: its force cap (never above the hardware's) and its speed cap.
SafetyLimits device_safety_limits(const RobotConfig& robot);

// Which limits acted on this tick (bit flags, stored with every telemetry sample).
enum SafetyFlag : unsigned {
  kForceClamped = 1u << 0,
  kSpeedLimited = 1u << 1,
  kWorkspaceWall = 1u << 2,
};

struct SafeCommand {
  Eigen::Vector3d force_n = Eigen::Vector3d::Zero();
  unsigned flags = 0;
  double requested_force_n = 0.0;  // magnitude before the clamp
};

// Applies the speed brake, then caps the force magnitude. The result never exceeds the cap,
// whatever the inputs (NaN or infinite requests give zero force and kForceClamped).
SafeCommand apply_safety_limits(const SafetyLimits& limits, const DeviceState& state,
                                const Eigen::Vector3d& requested_force_n);

}  // namespace bead::engine
