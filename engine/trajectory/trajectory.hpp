#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "engine/core/result.hpp"
#include "engine/trajectory/trajectory_point.hpp"
#include "engine/trajectory/trajectory_segment.hpp"
#include "engine/trajectory/trajectory_spec.hpp"

namespace bead::engine {

// A checked, compiled trajectory: any kind of TrajectorySpec, flattened into segments.
// Evaluation is analytic and allocates nothing, so it may run in the control tick.
// Outside [0, duration_s] it rests at its start and end points.
class Trajectory {
 public:
  // A trajectory that rests at the origin.
  Trajectory();

  // Checks every field (errors name it by its path under `path`, e.g. "spec.time_map.b_per_s")
  // and compiles the spec.
  static Result<Trajectory> build(const TrajectorySpec& spec, const std::string& path = "");
  // Rest-to-rest minimum jerk (Fligge eq 3). A duration that is not positive is a step at t = 0.
  static Trajectory min_jerk(const Eigen::Vector3d& from, const Eigen::Vector3d& to,
                             double duration_s);

  TrajectoryPoint at(double t_s) const {
    const TrajectorySegment& first = segments_[0];
    TrajectoryPoint p = first.at_local(t_s - first.start_s);
    for (std::size_t i = 1; i < segments_.size(); ++i) add_component(segments_[i], t_s, p);
    return p;
  }
  // For a progress-driven movement ("time_map": {"kind": "progress"}): the point where the
  // caller's tau puts it, with derivatives through the caller's tau rates.
  TrajectoryPoint at_tau(const TauState& tau) const;

  double duration_s() const { return duration_s_; }
  bool progress_driven() const { return segments_.size() == 1 && segments_[0].progress_driven; }
  const Eigen::Vector3d& start() const { return start_; }
  const Eigen::Vector3d& end() const { return end_; }
  // The integral of |jerk|^2 over [0, duration_s] (Amirabdollahian eq 1, twice Fligge eq 4's
  // C_j). Exact: every piece between segment boundaries is a polynomial in t of degree at most
  // 14, so 12-point Gauss-Legendre on each piece integrates its squared jerk (degree <= 22)
  // without error beyond rounding. Progress-driven movements are costed at their nominal pace.
  double jerk_cost() const;
  // Computed on each call (they are not needed in the tick).
  // Length of the path in metres (composite Gauss-Legendre on the speed, ~1e-12 relative).
  double path_length_m() const;
  const std::vector<TrajectorySegment>& segments() const { return segments_; }

 private:
  explicit Trajectory(std::vector<TrajectorySegment> segments);
  // A later component's displacement from its own start point, from its start on.
  static void add_component(const TrajectorySegment& s, double t_s, TrajectoryPoint& sum);
  std::vector<double> breakpoints() const;

  std::vector<TrajectorySegment> segments_;
  double duration_s_ = 0.0;
  Eigen::Vector3d start_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d end_ = Eigen::Vector3d::Zero();
};

}  // namespace bead::engine
