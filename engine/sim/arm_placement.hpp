#pragma once

#include <Eigen/Core>

namespace bead::engine {

// Joint positions of a two-link arm (shoulder ball, elbow hinge) whose wrist is placed at a
// target by inverse kinematics.
struct ArmPlacement {
  Eigen::Vector3d shoulder = Eigen::Vector3d::Zero();
  Eigen::Vector3d elbow = Eigen::Vector3d::Zero();
  Eigen::Vector3d wrist = Eigen::Vector3d::Zero();
  // Unit normal of the arm's plane, (wrist - shoulder) x (elbow offset from that line): the
  // elbow's hinge axis, defined also for a straight arm.
  Eigen::Vector3d elbow_axis = Eigen::Vector3d::UnitZ();
  bool reached = false;  // false: the target is out of reach; the wrist is the nearest point
};

// The elbow lies on a circle about the shoulder-target line; of it, the point furthest toward
// elbow_hint is chosen (e.g. down and outward for a relaxed arm). A target beyond reach (or
// closer than |upper - fore|) is replaced by the nearest reachable point on the same ray.
ArmPlacement place_two_link_arm(const Eigen::Vector3d& shoulder, const Eigen::Vector3d& target,
                                double upper_length, double fore_length,
                                const Eigen::Vector3d& elbow_hint);

}  // namespace bead::engine
