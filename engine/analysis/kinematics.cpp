#include "engine/analysis/kinematics.hpp"

#include <algorithm>

namespace bead::engine {

std::vector<Eigen::Vector3d> differentiate(const std::vector<Eigen::Vector3d>& p, double dt_s) {
  const std::size_t n = p.size();
  std::vector<Eigen::Vector3d> d(n, Eigen::Vector3d::Zero());
  if (n < 2) return d;
  d[0] = (p[1] - p[0]) / dt_s;
  d[n - 1] = (p[n - 1] - p[n - 2]) / dt_s;
  for (std::size_t k = 1; k + 1 < n; ++k) d[k] = (p[k + 1] - p[k - 1]) / (2.0 * dt_s);
  return d;
}

std::vector<Eigen::Vector3d> velocities(const SampledPath& path) {
  return differentiate(path.positions, path.dt_s);
}

std::vector<double> norms(const std::vector<Eigen::Vector3d>& v) {
  std::vector<double> out(v.size());
  for (std::size_t k = 0; k < v.size(); ++k) out[k] = v[k].norm();
  return out;
}

MovementSpan movement_span(const std::vector<double>& speed, double fraction) {
  MovementSpan span;
  if (speed.empty()) return span;
  span.peak =
      static_cast<std::size_t>(std::max_element(speed.begin(), speed.end()) - speed.begin());
  const double peak = speed[span.peak];
  if (!(peak > 0.0)) return span;
  const double threshold = fraction * peak;
  std::size_t first = speed.size(), last = 0;
  for (std::size_t k = 0; k < speed.size(); ++k) {
    if (speed[k] >= threshold) {
      if (first == speed.size()) first = k;
      last = k;
    }
  }
  span.onset = first;
  span.offset = last;
  return span;
}

int count_speed_peaks(const std::vector<double>& speed, const MovementSpan& span,
                      double hysteresis_m_per_s) {
  if (span.empty()) return 0;
  int peaks = 0;
  bool rising = true;  // looking for a maximum
  double extreme = speed[span.onset];
  for (std::size_t k = span.onset; k <= span.offset; ++k) {
    const double v = speed[k];
    if (rising) {
      if (v > extreme) extreme = v;
      if (v < extreme - hysteresis_m_per_s) {
        ++peaks;
        rising = false;
        extreme = v;
      }
    } else {
      if (v < extreme) extreme = v;
      if (v > extreme + hysteresis_m_per_s) {
        rising = true;
        extreme = v;
      }
    }
  }
  // A last maximum the span ends on (the speed falls below 5% just after it).
  if (rising) ++peaks;
  return peaks;
}

std::size_t point_of_minimal_velocity(const std::vector<double>& speed, const MovementSpan& span,
                                      double hysteresis_m_per_s) {
  if (span.empty()) return 0;
  std::size_t minimum = span.peak;
  for (std::size_t k = span.peak; k <= span.offset; ++k) {
    if (speed[k] < speed[minimum]) minimum = k;
    if (speed[k] > speed[minimum] + hysteresis_m_per_s) return minimum;  // it rises again
  }
  return span.offset;
}

}  // namespace bead::engine
