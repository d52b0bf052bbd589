#pragma once

#include <Eigen/Core>

#include "engine/device/device_state.hpp"

namespace bead::engine {

struct SafetyLimitsConfig {
  double force_cap_n = 100.0;  // never above the hardware cap (250 N)
  double speed_cap_m_per_s = 1.0;
  double speed_brake_ns_per_m = 200.0;  // extra damping applied while above the speed cap
};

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
SafeCommand apply_safety_limits(const SafetyLimitsConfig& limits, const DeviceState& state,
                                const Eigen::Vector3d& requested_force_n);

}  // namespace bead::engine
