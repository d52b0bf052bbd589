#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <vector>

#include "engine/analysis/kinematics.hpp"
#include "engine/trajectory/quintic.hpp"

namespace bead::engine {

// The minimum-jerk model of a movement's first sub-movement (Fligge): a general quintic (eq 6)
// from the onset to the PMV with the boundary states measured there (velocity and acceleration
// from a least-squares parabola over +-25 ms), compared with the hand
// over the same samples. residual_area_m2 = sum over time-matched samples of
// 0.5 (d_k + d_k+1) |m_k+1 - m_k| (d: hand to model distance, m: model positions).
struct MinJerkFit {
  static constexpr double kAdequateAreaM2 = 0.005;
  double residual_area_m2 = 0.0;
  double max_distance_m = 0.0;
  bool adequate = false;
  // The model itself, on t in [0, model.duration_s()] from sample `from` (path.time_at(from))
  // to sample `to`: for drawing it beside the hand's path. Zero length when there is no fit.
  Quintic model;
};

MinJerkFit fit_min_jerk(const SampledPath& path, std::size_t from, std::size_t to);

}  // namespace bead::engine
