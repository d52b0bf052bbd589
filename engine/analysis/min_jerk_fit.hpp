#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <vector>

#include "engine/analysis/kinematics.hpp"
#include "engine/trajectory/quintic.hpp"

namespace bead::engine {

// The minimum-jerk model of a movement's first sub-movement (Fligge): a general quintic (eq 6)
// from the onset to the PMV with the boundary states measured there (velocity and acceleration
// from a least-squares parabola over +-25 ms), compared with the hand over the same samples.
// Fligge judges a fit adequate below 0.005 m² of "residual area" without defining the area; Bead
// takes the ribbon between the two paths, swept along the model:
//   residual_area_m2 = sum_k 0.5 (d_k + d_k+1) |m_k+1 - m_k|
// with m_k the model at sample k's time and d_k the hand's distance to it (time-matched), and,
// as a second reading of the same rule, path_residual_area_m2 the same sum with d_k the hand's
// distance to the nearest point of the model's path (path-matched: a hand on the model's path
// but early or late adds nothing). path_residual_area_m2 <= residual_area_m2.
struct MinJerkFit {
  static constexpr double kAdequateAreaM2 = 0.005;
  double residual_area_m2 = 0.0;
  double max_distance_m = 0.0;
  bool adequate = false;
  double path_residual_area_m2 = 0.0;
  bool path_adequate = false;
  // The model itself, on t in [0, model.duration_s()] from sample `from` (path.time_at(from))
  // to sample `to`: for drawing it beside the hand's path. Zero length when there is no fit.
  Quintic model;
};

MinJerkFit fit_min_jerk(const SampledPath& path, std::size_t from, std::size_t to);

}  // namespace bead::engine
