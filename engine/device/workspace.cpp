#include "engine/device/workspace.hpp"

#include <cmath>
#include <cstdio>
#include <numbers>

namespace bead::engine {

CylinderCoordinates to_cylinder(const RobotConfig& robot, const Eigen::Vector3d& p) {
  const double dx = robot.radial_centre_m() - p.x();
  const double dy = p.y();
  return {std::hypot(dx, dy), std::atan2(dy, dx), p.z()};
}

std::string workspace_violation(const RobotConfig& robot, const Eigen::Vector3d& p,
                                double margin_m) {
  if (!p.allFinite()) return "is not a finite point";
  const CylinderCoordinates c = to_cylinder(robot, p);
  char text[160];
  const double r_lo = robot.radial_min_m + margin_m, r_hi = robot.radial_max_m - margin_m;
  const double z_hi = robot.vertical_travel_m - margin_m;
  const double rot = robot.base_rotation_limit_rad - margin_m / std::max(c.radius_m, 1e-6);
  // In a therapist's units: cm and degrees.
  constexpr double kCm = 100.0;
  constexpr double kDeg = 180.0 / std::numbers::pi;
  if (c.radius_m < r_lo || c.radius_m > r_hi) {
    std::snprintf(
        text, sizeof text,
        "is %.1f cm from the robot's column axis; the robot reaches %.1f to %.1f cm from it",
        c.radius_m * kCm, r_lo * kCm, r_hi * kCm);
    return text;
  }
  if (std::abs(c.rotation_rad) > rot) {
    std::snprintf(text, sizeof text,
                  "needs the robot to turn %.0f°, and the robot turns at most ±%.0f°",
                  std::abs(c.rotation_rad) * kDeg, rot * kDeg);
    return text;
  }
  if (std::abs(c.height_m) > z_hi) {
    std::snprintf(text, sizeof text, "is %.1f cm %s the centre; the robot moves %.1f cm up or down",
                  std::abs(c.height_m) * kCm, c.height_m > 0 ? "above" : "below", z_hi * kCm);
    return text;
  }
  return {};
}

}  // namespace bead::engine
