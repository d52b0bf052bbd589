#pragma once

#include <Eigen/Core>

namespace bead::engine {

// The HapticMaster's reachable volume, a cylinder segment about the robot's column (docs/api.md).
// Base frame: origin at the workspace centre, x forward (away from the patient's chest), y to the
// patient's right, z up. The vertical column axis stands at (column_x_m, 0, *); the arm extends
// from it toward -x (toward the patient). An end effector at radius r and base angle theta is at
//   p = (column_x_m - r cos(theta), -r sin(theta), z),
// so a positive theta (right-handed about +z) swings it toward -y, the patient's left.
struct Workspace {
  double column_x_m = 0.46;
  double radial_min_m = 0.28;
  double radial_max_m = 0.64;
  double base_rotation_limit_rad = 0.5;  // theta in [-limit, +limit]
  double vertical_travel_m = 0.2;        // z in [-travel, +travel]
};

struct CylindricalPosition {
  double radius_m = 0.0;  // horizontal distance from the column axis
  double angle_rad = 0.0;
  double height_m = 0.0;
};

CylindricalPosition to_cylindrical(const Workspace& workspace, const Eigen::Vector3d& position_m);
Eigen::Vector3d to_cartesian(const Workspace& workspace, const CylindricalPosition& cylindrical);

// True when the point lies in the workspace, enlarged by tolerance_m on every face (the angular
// faces by tolerance_m along the arc at the point's radius).
bool workspace_contains(const Workspace& workspace, const Eigen::Vector3d& position_m,
                        double tolerance_m = 0.0);
// The nearest point in cylindrical coordinates: each coordinate clamped to its range.
Eigen::Vector3d clamp_to_workspace(const Workspace& workspace, const Eigen::Vector3d& position_m);

}  // namespace bead::engine
