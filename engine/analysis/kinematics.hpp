#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <vector>

namespace bead::engine {

// A movement sampled uniformly: positions every dt_s from t0_s (docs/architecture.md "Analysis").
struct SampledPath {
  double t0_s = 0.0;
  double dt_s = 0.001;
  std::vector<Eigen::Vector3d> positions;

  double time_at(std::size_t k) const { return t0_s + static_cast<double>(k) * dt_s; }
};

// Velocity by central differences, one-sided at the ends (no filter).
std::vector<Eigen::Vector3d> velocities(const SampledPath& path);
// The same differences applied to the velocities: acceleration.
std::vector<Eigen::Vector3d> differentiate(const std::vector<Eigen::Vector3d>& v, double dt_s);
std::vector<double> norms(const std::vector<Eigen::Vector3d>& v);

// Onset and offset: the first and last sample whose speed is at or above `fraction` of the
// peak. Empty (onset > offset) when the peak is zero.
struct MovementSpan {
  std::size_t onset = 1;
  std::size_t offset = 0;
  std::size_t peak = 0;  // the sample of the peak speed
  bool empty() const { return onset > offset; }
};
MovementSpan movement_span(const std::vector<double>& speed, double fraction = 0.05);

// Speed peaks between onset and offset, counted with a hysteresis of `hysteresis_m_per_s`: a peak
// counts once the speed has fallen that far below it (or the span ends), so noise smaller than
// the hysteresis adds none.
int count_speed_peaks(const std::vector<double>& speed, const MovementSpan& span,
                      double hysteresis_m_per_s);

// The point of minimal velocity after the main peak (Fligge): the first local minimum of speed
// after the peak that the speed then rises from by more than the hysteresis, or the offset when
// it only falls (one sub-movement, rest to rest).
std::size_t point_of_minimal_velocity(const std::vector<double>& speed, const MovementSpan& span,
                                      double hysteresis_m_per_s);

}  // namespace bead::engine
