#include "engine/sim/workspace.hpp"

#include <algorithm>
#include <cmath>

namespace bead::engine {

CylindricalPosition to_cylindrical(const Workspace& workspace, const Eigen::Vector3d& position_m) {
  const double forward = workspace.column_x_m - position_m.x();  // r cos(theta)
  const double lateral = -position_m.y();                        // r sin(theta)
  return {std::hypot(forward, lateral), std::atan2(lateral, forward), position_m.z()};
}

Eigen::Vector3d to_cartesian(const Workspace& workspace, const CylindricalPosition& cylindrical) {
  const double r = cylindrical.radius_m;
  return {workspace.column_x_m - r * std::cos(cylindrical.angle_rad),
          -r * std::sin(cylindrical.angle_rad), cylindrical.height_m};
}

bool workspace_contains(const Workspace& workspace, const Eigen::Vector3d& position_m,
                        double tolerance_m) {
  if (!position_m.allFinite()) return false;
  const CylindricalPosition c = to_cylindrical(workspace, position_m);
  const double angle_tolerance = c.radius_m > 0.0 ? tolerance_m / c.radius_m : 0.0;
  return c.radius_m >= workspace.radial_min_m - tolerance_m &&
         c.radius_m <= workspace.radial_max_m + tolerance_m &&
         std::abs(c.angle_rad) <= workspace.base_rotation_limit_rad + angle_tolerance &&
         std::abs(c.height_m) <= workspace.vertical_travel_m + tolerance_m;
}

Eigen::Vector3d clamp_to_workspace(const Workspace& workspace, const Eigen::Vector3d& position_m) {
  CylindricalPosition c = to_cylindrical(workspace, position_m);
  c.radius_m = std::clamp(c.radius_m, workspace.radial_min_m, workspace.radial_max_m);
  c.angle_rad = std::clamp(c.angle_rad, -workspace.base_rotation_limit_rad,
                           workspace.base_rotation_limit_rad);
  c.height_m = std::clamp(c.height_m, -workspace.vertical_travel_m, workspace.vertical_travel_m);
  return to_cartesian(workspace, c);
}

}  // namespace bead::engine
