#include "engine/control/safety_limits.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace bead::engine {

namespace {

// A non-negative limit; NaN counts as the most restrictive value, zero.
double sane_limit(double value, double upper) {
  return std::isnan(value) ? 0.0 : std::clamp(value, 0.0, upper);
}

// |v| without overflow for huge finite components.
double magnitude(const Eigen::Vector3d& v) {
  const double scale = v.cwiseAbs().maxCoeff();
  if (!(scale > 0.0) || !std::isfinite(scale)) return scale;
  return scale * (v / scale).norm();
}

}  // namespace

SafetyLimits device_safety_limits(const RobotConfig& robot) {
  SafetyLimits limits;
  limits.force_cap_n = robot.device_force_cap_n();
  limits.speed_cap_m_per_s = robot.speed_cap_m_per_s;
  return limits;
}

SafeCommand apply_safety_limits(const SafetyLimits& limits, const DeviceState& state,
                                const Eigen::Vector3d& requested_force_n) {
  SafeCommand out;
  const double force_cap = sane_limit(limits.force_cap_n, std::numeric_limits<double>::max());
  const double speed_cap = sane_limit(limits.speed_cap_m_per_s, std::numeric_limits<double>::max());
  const double brake = sane_limit(limits.speed_brake_ns_per_m, std::numeric_limits<double>::max());

  if (!requested_force_n.allFinite()) {
    out.requested_force_n = std::numeric_limits<double>::infinity();
    out.flags = kForceClamped;
    return out;
  }
  out.requested_force_n = magnitude(requested_force_n);
  Eigen::Vector3d force = requested_force_n;

  // Speed brake: above the cap the controller may not push further along the motion, and a
  // damper acts on the excess speed (continuous at the cap, so the force does not jump there).
  const Eigen::Vector3d& v = state.velocity;
  if (!v.allFinite()) {
    out.flags = kSpeedLimited;
    return out;  // no trustworthy state: command nothing
  }
  const double speed = magnitude(v);
  if (speed > speed_cap) {
    out.flags |= kSpeedLimited;
    const Eigen::Vector3d dir = v / speed;
    const double along = force.dot(dir);
    if (along > 0.0) force -= along * dir;
    force -= brake * (speed - speed_cap) * dir;
  }

  if (!force.allFinite()) {  // only a runaway brake term can get here
    out.flags |= kForceClamped;
    return out;
  }
  const double scale = force.cwiseAbs().maxCoeff();
  if (scale > 0.0) {
    const Eigen::Vector3d unit_scaled = force / scale;  // |.| in [1, sqrt 3]: no overflow
    const double n = unit_scaled.norm();
    if (scale * n > force_cap) {
      out.flags |= kForceClamped;
      // Just under the cap, so that rounding in the caller's norm never reads above it.
      force =
          unit_scaled * ((force_cap / n) * (1.0 - 4.0 * std::numeric_limits<double>::epsilon()));
    }
  }
  out.force_n = force;
  return out;
}

}  // namespace bead::engine
