#include "engine/control/workspace_wall.hpp"

#include <algorithm>
#include <cmath>

#include "engine/device/workspace.hpp"

namespace bead::engine {
namespace {

// One face: `distance` from it (positive inside) and the inward unit normal.
void push_from_face(const WorkspaceWallConfig& wall, double distance, const Eigen::Vector3d& inward,
                    const Eigen::Vector3d& velocity, WallForce& out) {
  const double depth = wall.margin_m - distance;
  if (!(depth > 0.0)) return;
  const double outward_speed = std::max(0.0, -inward.dot(velocity));
  const double push = wall.stiffness_n_per_m * depth + wall.damping_ns_per_m * outward_speed;
  out.force_n += push * inward;
  out.penetration_m = std::max(out.penetration_m, depth);
}

}  // namespace

WallForce workspace_wall_force(const RobotConfig& robot, const WorkspaceWallConfig& wall,
                               const Eigen::Vector3d& position, const Eigen::Vector3d& velocity) {
  WallForce out;
  if (!position.allFinite() || !velocity.allFinite() || !(wall.margin_m > 0.0)) return out;
  const CylinderCoordinates c = to_cylinder(robot, position);
  // Radial unit vector away from the column axis, and the direction of increasing rotation
  // (p = (x_c - r cos th, r sin th, z): dp/dth = r (sin th, cos th, 0)).
  const double s = std::sin(c.rotation_rad);
  const double k = std::cos(c.rotation_rad);
  const Eigen::Vector3d radial(-k, s, 0.0);
  const Eigen::Vector3d tangential(s, k, 0.0);
  push_from_face(wall, c.radius_m - robot.radial_min_m, radial, velocity, out);
  push_from_face(wall, robot.radial_max_m - c.radius_m, -radial, velocity, out);
  const double limit = robot.base_rotation_limit_rad;
  push_from_face(wall, c.radius_m * (limit - c.rotation_rad), -tangential, velocity, out);
  push_from_face(wall, c.radius_m * (limit + c.rotation_rad), tangential, velocity, out);
  push_from_face(wall, robot.vertical_travel_m - c.height_m, -Eigen::Vector3d::UnitZ(), velocity,
                 out);
  push_from_face(wall, robot.vertical_travel_m + c.height_m, Eigen::Vector3d::UnitZ(), velocity,
                 out);
  return out;
}

}  // namespace bead::engine
