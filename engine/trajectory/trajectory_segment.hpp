#pragma once

#include <Eigen/Core>
#include <string>

#include "engine/trajectory/quintic.hpp"
#include "engine/trajectory/tau_polynomials.hpp"
#include "engine/trajectory/time_map.hpp"
#include "engine/trajectory/trajectory_point.hpp"

namespace bead::engine {

// One compiled movement: a shape on tau, its time map, and where it sits in a superposition
// (Amirabdollahian eqs 16-18). Evaluation allocates nothing.
struct TrajectorySegment {
  enum class Shape { min_jerk, tau7, up_and_over, quintic };

  Shape shape = Shape::min_jerk;
  double start_s = 0.0;
  double duration_s = 0.0;
  TimeMap time_map;
  bool progress_driven = false;
  Eigen::Vector3d from = Eigen::Vector3d::Zero();  // start and end positions (every shape)
  Eigen::Vector3d to = Eigen::Vector3d::Zero();
  OddTau7 tau7;
  double height_m = 0.0;
  Quintic quintic;
  bool starts_at_rest = true;  // zero velocity and acceleration at its ends
  bool ends_at_rest = true;
  // Every segment after the first adds its displacement from its own start point.
  bool relative = false;
  std::string field;  // the spec path it came from, for messages

  // At tau (with its time derivatives), in the segment's own frame.
  TrajectoryPoint at_tau(const TauState& tau) const;
  // At time t_s since the segment's start.
  TrajectoryPoint at_local(double t_s) const { return at_tau(time_map.at(t_s)); }
};

}  // namespace bead::engine
