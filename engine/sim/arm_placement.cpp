#include "engine/sim/arm_placement.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace bead::engine {

namespace {

// A unit vector perpendicular to `axis`, as close to `hint` as possible.
Eigen::Vector3d perpendicular_toward(const Eigen::Vector3d& axis, const Eigen::Vector3d& hint) {
  for (const Eigen::Vector3d& h :
       {hint, Eigen::Vector3d(0.0, 0.0, -1.0), Eigen::Vector3d(0.0, 1.0, 0.0)}) {
    const Eigen::Vector3d p = h - h.dot(axis) * axis;
    if (p.norm() > 1e-6) return p.normalized();
  }
  return axis.unitOrthogonal();
}

}  // namespace

ArmPlacement place_two_link_arm(const Eigen::Vector3d& shoulder, const Eigen::Vector3d& target,
                                double upper_length, double fore_length,
                                const Eigen::Vector3d& elbow_hint) {
  ArmPlacement out;
  out.shoulder = shoulder;
  const double l1 = upper_length;
  const double l2 = fore_length;
  const Eigen::Vector3d to_target = target - shoulder;
  const double distance = to_target.norm();
  const Eigen::Vector3d dir =
      distance > 1e-9 ? Eigen::Vector3d(to_target / distance) : Eigen::Vector3d(1.0, 0.0, 0.0);

  const double d_min = std::abs(l1 - l2);
  const double d_max = l1 + l2;
  const double d = std::clamp(distance, std::max(d_min, 1e-9), d_max);
  out.reached = distance >= d_min && distance <= d_max;

  // Law of cosines: the elbow projects onto the shoulder-wrist line at a from the shoulder.
  const double a = (l1 * l1 - l2 * l2 + d * d) / (2.0 * d);
  const double h = std::sqrt(std::max(0.0, l1 * l1 - a * a));
  const Eigen::Vector3d bend = perpendicular_toward(dir, elbow_hint);
  out.elbow = shoulder + a * dir + h * bend;
  out.elbow_axis = dir.cross(bend);
  out.wrist = out.reached ? target : Eigen::Vector3d(shoulder + d * dir);
  return out;
}

}  // namespace bead::engine
