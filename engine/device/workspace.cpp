#include "engine/device/workspace.hpp"

#include <cmath>
#include <cstdio>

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
  if (c.radius_m < r_lo || c.radius_m > r_hi) {
    std::snprintf(text, sizeof text,
                  "is %.3f m from the robot's column axis; the workspace spans %.3f..%.3f m",
                  c.radius_m, r_lo, r_hi);
    return text;
  }
  if (std::abs(c.rotation_rad) > rot) {
    std::snprintf(text, sizeof text,
                  "needs a base rotation of %.3f rad; the workspace allows +-%.3f rad",
                  c.rotation_rad, rot);
    return text;
  }
  if (std::abs(c.height_m) > z_hi) {
    std::snprintf(text, sizeof text, "is at height %.3f m; the workspace allows +-%.3f m",
                  c.height_m, z_hi);
    return text;
  }
  return {};
}

}  // namespace bead::engine
