#pragma once

#include <Eigen/Core>
#include <vector>

#include "engine/core/result.hpp"
#include "engine/device/robot_config.hpp"

namespace bead::engine {

// A patient's comfortable workspace from the points their hand reached in a calibration
// (docs/api.md "Reach calibration"): the ellipsoid centred on the points' mean whose axes are
// their principal directions and whose semi-axes are the points' farthest distance from the
// centre along each. Plain data; the fit is deterministic for the same points in the same order.
struct ReachWorkspace {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  // Columns: the principal directions, the widest spread first; each unit length, its largest
  // component positive.
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();
  Eigen::Vector3d semi_axes_m = Eigen::Vector3d::Constant(0.1);

  // The distance from the centre to the ellipsoid's surface along `direction` (any length > 0).
  double reach_along(const Eigen::Vector3d& direction) const;
  // How far `p` lies beyond the surface, along the ray from the centre through it (0 inside).
  double beyond_by(const Eigen::Vector3d& p) const;
};

// What a calibration needs to be a workspace at all.
struct ReachCalibrationLimits {
  int min_points = 20;
  double min_span_m = 0.05;       // the two widest directions must each span this much
  double min_semi_axis_m = 0.01;  // a flatter direction is given this extent
};

// The workspace of `points` (robot coordinates, metres). Errors (field "points"): too few
// points, a point outside the robot's workspace, a range too small to plan in; each says what
// to do.
Result<ReachWorkspace> fit_reach_workspace(const std::vector<Eigen::Vector3d>& points,
                                           const RobotConfig& robot,
                                           const ReachCalibrationLimits& limits = {});

// The workspace of a patient who reaches everywhere the robot does, for what has no
// calibration to go by (a preset's picture, a plan checked before any patient has one).
ReachWorkspace nominal_reach_workspace(const RobotConfig& robot);

}  // namespace bead::engine
