#pragma once

#include <Eigen/Core>
#include <optional>

#include "engine/analysis/kinematics.hpp"
#include "engine/analysis/min_jerk_fit.hpp"
#include "engine/core/result.hpp"
#include "engine/trajectory/trajectory.hpp"

namespace bead::engine {

// Bumped whenever a metric's definition or computation changes: stored results carry it, so
// they can be recomputed (bead reanalyze).
inline constexpr int kAnalysisVersion = 2;

// What is known about a movement besides its samples (all optional).
struct MovementContext {
  std::optional<double> cue_s;            // when the movement was asked for (session time)
  const Trajectory* planned = nullptr;    // the planned path, in the samples' time frame
  double planned_start_s = 0.0;           // when the planned path starts
  std::optional<Eigen::Vector3d> target;  // where it should end
};

// Fligge's point of minimal velocity: where the first sub-movement gives way to the next.
// Distinct when the speed rises again after it by more than the hysteresis (two overlapping
// sub-movements); otherwise there is none, and the point is the movement's end (its offset),
// where a single rest-to-rest sub-movement stops.
struct PointOfMinimalVelocity {
  double time_s = 0.0;
  double speed_m_per_s = 0.0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  bool distinct = false;
};

// The metrics of one movement (docs/architecture.md "Analysis"; names as in the JSON of
// docs/api.md).
struct MovementMetrics {
  double onset_s = 0.0;
  double offset_s = 0.0;
  double movement_time_s = 0.0;
  std::optional<double> reaction_time_s;  // cue to onset
  double peak_speed_m_per_s = 0.0;
  double peak_speed_time_s = 0.0;
  double mean_peak_speed_ratio = 0.0;  // mean speed from onset to offset / peak speed
  int speed_peaks = 0;
  PointOfMinimalVelocity pmv;
  double path_length_m = 0.0;
  double path_length_ratio = 0.0;         // path length / straight-line distance, onset to offset
  std::optional<double> max_deviation_m;  // from the planned path
  std::optional<double> rms_deviation_m;
  std::optional<double> endpoint_error_m;  // the last sample's position to the target
  MinJerkFit min_jerk_fit;
  double sparc = 0.0;
  double ldlj = 0.0;
};

struct AnalysisConfig {
  double onset_fraction = 0.05;  // of the peak speed
  // Of the peak speed: a dip this deep separates speed peaks (and marks the PMV), so noise
  // smaller than it adds none.
  double peak_hysteresis = 0.1;
  double min_peak_speed_m_per_s = 1e-3;  // below it there is no movement
};

// An Error "no_movement" when the speed never reaches min_peak_speed_m_per_s (or there are
// fewer than 5 samples), rather than NaN metrics.
Result<MovementMetrics> analyze_movement(const SampledPath& path, const MovementContext& context,
                                         const AnalysisConfig& config = {});

}  // namespace bead::engine
