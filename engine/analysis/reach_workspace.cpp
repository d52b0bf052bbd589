#include "engine/analysis/reach_workspace.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include "engine/device/workspace.hpp"

namespace bead::engine {
namespace {

std::string cm(double m) {
  char text[32];
  std::snprintf(text, sizeof text, "%.1f cm", m * 100.0);
  return text;
}

std::string point_text(const Eigen::Vector3d& p) {
  char text[96];
  std::snprintf(text, sizeof text, "(%.3f, %.3f, %.3f)", p.x(), p.y(), p.z());
  return text;
}

// Each direction with its largest component positive, so the same points give the same axes.
void orient(Eigen::Matrix3d& axes) {
  for (int i = 0; i < 3; ++i) {
    Eigen::Index largest = 0;
    axes.col(i).cwiseAbs().maxCoeff(&largest);
    if (axes(largest, i) < 0.0) axes.col(i) = -axes.col(i);
  }
}

}  // namespace

double ReachWorkspace::reach_along(const Eigen::Vector3d& direction) const {
  const double norm = direction.norm();
  if (!(norm > 0.0)) return 0.0;
  const Eigen::Vector3d in_axes = axes.transpose() * (direction / norm);
  const double s = in_axes.cwiseQuotient(semi_axes_m).norm();
  return s > 0.0 ? 1.0 / s : 0.0;
}

double ReachWorkspace::beyond_by(const Eigen::Vector3d& p) const {
  const Eigen::Vector3d d = p - centre;
  const double distance = d.norm();
  if (distance == 0.0) return 0.0;
  return std::max(0.0, distance - reach_along(d));
}

Result<ReachWorkspace> fit_reach_workspace(const std::vector<Eigen::Vector3d>& points,
                                           const RobotConfig& robot,
                                           const ReachCalibrationLimits& limits) {
  if (static_cast<int>(points.size()) < limits.min_points) {
    return Error{ErrorCode::invalid_field,
                 "a calibration needs at least " + std::to_string(limits.min_points) +
                     " points (got " + std::to_string(points.size()) +
                     "); record the arm moving through its whole comfortable range",
                 "points"};
  }
  for (std::size_t i = 0; i < points.size(); ++i) {
    const std::string outside = workspace_violation(robot, points[i]);
    if (!outside.empty()) {
      return Error{ErrorCode::invalid_field,
                   "point " + std::to_string(i) + " " + point_text(points[i]) + " " + outside +
                       ": a calibration records points this robot reached (in metres, from the "
                       "centre of its workspace); record it again on this robot",
                   "points[" + std::to_string(i) + "]"};
    }
  }
  ReachWorkspace w;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const auto& p : points) sum += p;
  w.centre = sum / static_cast<double>(points.size());
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  for (const auto& p : points) covariance += (p - w.centre) * (p - w.centre).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(covariance);
  // Eigen gives the eigenvalues in increasing order.
  for (int i = 0; i < 3; ++i) w.axes.col(i) = solver.eigenvectors().col(2 - i);
  orient(w.axes);
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  for (const auto& p : points) {
    const Eigen::Vector3d q = w.axes.transpose() * (p - w.centre);
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
  }
  // The widest first by how far the points spread (a variance can rank them otherwise).
  std::array<int, 3> order{0, 1, 2};
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return hi[a] - lo[a] > hi[b] - lo[b]; });
  const Eigen::Matrix3d axes = w.axes;
  for (int i = 0; i < 3; ++i) {
    const int k = order[static_cast<std::size_t>(i)];
    w.axes.col(i) = axes.col(k);
    w.semi_axes_m[i] = std::max({-lo[k], hi[k], limits.min_semi_axis_m});
    const double span = hi[k] - lo[k];
    if (i < 2 && span < limits.min_span_m) {
      return Error{ErrorCode::invalid_field,
                   "the points span only " + cm(span) + " in their " +
                       (i == 0 ? "widest" : "second-widest") + " direction (at least " +
                       cm(limits.min_span_m) +
                       " is needed); move the arm as far as is comfortable forward, back and to "
                       "each side",
                   "points"};
    }
  }
  return w;
}

ReachWorkspace nominal_reach_workspace(const RobotConfig& robot) {
  // The largest axis-aligned ellipsoid about the centre kept 2 cm inside the cylinder segment:
  // forward to the column's inner radius, sideways to the base's turn, up and down its travel.
  constexpr double kInsideM = 0.02;
  const double forward = robot.radial_centre_m() - robot.radial_min_m - kInsideM;
  const double sideways =
      robot.radial_centre_m() * std::tan(robot.base_rotation_limit_rad) * 0.9 - kInsideM;
  const double vertical = robot.vertical_travel_m - kInsideM;
  ReachWorkspace w;
  w.axes.col(0) = Eigen::Vector3d::UnitY();
  w.axes.col(1) = Eigen::Vector3d::UnitZ();
  w.axes.col(2) = Eigen::Vector3d::UnitX();
  w.semi_axes_m = {sideways, vertical, forward};
  return w;
}

}  // namespace bead::engine
