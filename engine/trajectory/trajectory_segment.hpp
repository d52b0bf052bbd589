#pragma once

#include <Eigen/Core>
#include <algorithm>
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
  TrajectoryPoint at_tau(const TauState& tau) const {
    switch (shape) {
      case Shape::min_jerk:
        return along(through_time_map(min_jerk_shape(tau.tau), tau));
      case Shape::tau7:
        return along(through_time_map(tau7.at(tau.tau), tau));
      case Shape::up_and_over: {
        TrajectoryPoint p = along(through_time_map(tau7.at(tau.tau), tau));
        add_lift(tau, p);
        return p;
      }
      case Shape::quintic:
        break;
    }
    return quintic_at_tau(tau);
  }
  // At time t_s since the segment's start.
  TrajectoryPoint at_local(double t_s) const {
    if (shape == Shape::min_jerk && time_map.linear()) return min_jerk_linear(t_s);
    return at_tau(time_map.at(t_s));
  }

 private:
  // Fligge eq 3 directly in e = t / d, without the general chain rule: the common case.
  TrajectoryPoint min_jerk_linear(double t_s) const {
    if (!(t_s >= 0.0)) return resting_at(from);
    if (t_s > duration_s || !(duration_s > 0.0)) return resting_at(to);
    const double r = time_map.inverse_duration();
    return along(min_jerk_in_e(t_s == duration_s ? 1.0 : t_s * r, r));
  }
  static TrajectoryPoint resting_at(const Eigen::Vector3d& p) {
    TrajectoryPoint rest;
    rest.position = p;
    return rest;
  }
  // The point at shape value s (0 at from, 1 at to) of a straight-line shape.
  TrajectoryPoint along(const Derivatives& s) const {
    const Eigen::Vector3d delta = to - from;
    // Blend rather than from + s delta: exact at s = 0 and s = 1.
    return {(1.0 - s.value) * from + s.value * to, s.d1 * delta, s.d2 * delta, s.d3 * delta};
  }
  TrajectoryPoint quintic_at_tau(const TauState& tau) const;
  void add_lift(const TauState& tau, TrajectoryPoint& p) const;
};

}  // namespace bead::engine
