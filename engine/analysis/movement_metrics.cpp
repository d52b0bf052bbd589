#include "engine/analysis/movement_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "engine/analysis/polyline_distance.hpp"
#include "engine/analysis/smoothness.hpp"

namespace bead::engine {
namespace {

constexpr std::size_t kMinSamples = 5;
constexpr int kPlannedPathSamples = 2000;

}  // namespace

Result<MovementMetrics> analyze_movement(const SampledPath& path, const MovementContext& context,
                                         const AnalysisConfig& config) {
  const std::size_t n = path.positions.size();
  if (n < kMinSamples) {
    return Error{engine::ErrorCode::no_movement,
                 "no movement found: " + std::to_string(n) + " samples, at least " +
                     std::to_string(kMinSamples) + " are needed",
                 ""};
  }
  const auto velocity = velocities(path);
  const auto speed = norms(velocity);
  const MovementSpan span = movement_span(speed, config.onset_fraction);
  if (span.empty() || speed[span.peak] < config.min_peak_speed_m_per_s) {
    return Error{engine::ErrorCode::no_movement,
                 "no movement found: the peak speed is " + std::to_string(speed[span.peak]) +
                     " m/s, below " + std::to_string(config.min_peak_speed_m_per_s) + " m/s",
                 ""};
  }
  MovementMetrics m;
  const double peak = speed[span.peak];
  const double hysteresis = config.peak_hysteresis * peak;
  m.onset_s = path.time_at(span.onset);
  m.offset_s = path.time_at(span.offset);
  m.movement_time_s = m.offset_s - m.onset_s;
  if (context.cue_s) m.reaction_time_s = m.onset_s - *context.cue_s;
  m.peak_speed_m_per_s = peak;
  m.peak_speed_time_s = path.time_at(span.peak);
  double sum = 0.0;
  for (std::size_t k = span.onset; k <= span.offset; ++k) sum += speed[k];
  m.mean_peak_speed_ratio = sum / static_cast<double>(span.offset - span.onset + 1) / peak;
  m.speed_peaks = count_speed_peaks(speed, span, hysteresis);

  const std::size_t pmv = point_of_minimal_velocity(speed, span, hysteresis);
  m.pmv = {path.time_at(pmv), speed[pmv], path.positions[pmv], pmv < span.offset};

  for (std::size_t k = span.onset; k < span.offset; ++k)
    m.path_length_m += (path.positions[k + 1] - path.positions[k]).norm();
  const double straight = (path.positions[span.offset] - path.positions[span.onset]).norm();
  m.path_length_ratio = straight > 0.0 ? m.path_length_m / straight : 0.0;

  if (context.planned != nullptr) {
    std::vector<Eigen::Vector3d> planned(kPlannedPathSamples + 1);
    const double d = context.planned->duration_s();
    for (int i = 0; i <= kPlannedPathSamples; ++i)
      planned[static_cast<std::size_t>(i)] =
          context.planned->at(d * i / kPlannedPathSamples).position;
    double max = 0.0, sum_sq = 0.0;
    PolylineDistance to_planned(planned);
    for (std::size_t k = span.onset; k <= span.offset; ++k) {
      const double e = to_planned.next(path.positions[k]);
      max = std::max(max, e);
      sum_sq += e * e;
    }
    m.max_deviation_m = max;
    m.rms_deviation_m = std::sqrt(sum_sq / static_cast<double>(span.offset - span.onset + 1));
  }
  if (context.target) m.endpoint_error_m = (path.positions.back() - *context.target).norm();

  m.min_jerk_fit = fit_min_jerk(path, span.onset, pmv);
  const double rate = 1.0 / path.dt_s;
  const std::size_t count = span.offset - span.onset + 1;
  m.sparc = sparc(speed.data() + span.onset, count, rate);
  m.ldlj = ldlj_from_speed(speed.data() + span.onset, count, rate);
  return m;
}

}  // namespace bead::engine
