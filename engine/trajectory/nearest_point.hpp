#pragma once

#include <Eigen/Core>
#include <limits>

namespace bead::engine {

// Sampling and refinement budget of nearest_path_parameter. The refinement shrinks the bracket
// by 0.618 per iteration: 40 take two sample spacings down to ~1e-9 of the window.
struct NearestPathSearch {
  static constexpr int kCoarseSamples = 16;
  static constexpr int kRefineIterations = 40;
};

// The parameter u in [max(0, hint - window), min(duration, hint + window)] whose position_at(u)
// (an Eigen::Vector3d) is nearest to `point`, e.g. for the active mode's bead that follows the
// patient's progress. Evenly spaced samples find the best neighbourhood, which golden-section
// search then refines; only the window is searched, so a path that comes close to itself
// further on is not mistaken for progress. Fixed cost, no allocation. The hint is clamped to
// [0, duration] (NaN: 0), a negative or NaN window counts as 0, and a duration that is not
// positive gives 0.
template <typename PositionAt>
double nearest_path_parameter(const PositionAt& position_at, double duration,
                              const Eigen::Vector3d& point, double hint, double window) {
  if (!(duration > 0.0)) return 0.0;
  if (!(hint >= 0.0)) hint = 0.0;  // NaN too
  if (hint > duration) hint = duration;
  if (!(window > 0.0)) window = 0.0;
  const double lo = hint - window > 0.0 ? hint - window : 0.0;
  const double hi = hint + window < duration ? hint + window : duration;
  if (!(hi > lo)) return lo;

  double best_u = lo;
  double best = std::numeric_limits<double>::infinity();
  // Strict comparisons: of equally near parameters the first evaluated wins.
  const auto consider = [&](double u, const Eigen::Vector3d& p) {
    const double d2 = (p - point).squaredNorm();
    if (d2 < best) {
      best = d2;
      best_u = u;
    }
    return d2;
  };
  const auto distance2 = [&](double u) { return consider(u, position_at(u)); };
  // Where the path rests (a min-jerk end), rounding can put an interior parameter a hair nearer
  // than the window's end; the end is then the answer. This bounds the rounding of
  // |p - point|^2 for coordinates the size of p and point.
  constexpr double kEps = std::numeric_limits<double>::epsilon();
  const auto rounding = [&](const Eigen::Vector3d& p) {
    return 16.0 * kEps * (p.squaredNorm() + point.squaredNorm());
  };

  constexpr int n = NearestPathSearch::kCoarseSamples;
  const double step = (hi - lo) / (n - 1);
  const Eigen::Vector3d p_lo = position_at(lo);
  const double f_lo = consider(lo, p_lo);
  int best_k = 0;
  for (int k = 1; k < n - 1; ++k) {
    const double before = best;
    distance2(lo + k * step);
    if (best < before) best_k = k;
  }
  const Eigen::Vector3d p_hi = position_at(hi);
  const double before_hi = best;
  const double f_hi = consider(hi, p_hi);
  if (best < before_hi) best_k = n - 1;

  // Golden section on the bracket between the best sample's neighbours.
  double a = best_k > 0 ? lo + (best_k - 1) * step : lo;
  double b = best_k < n - 1 ? lo + (best_k + 1) * step : hi;
  constexpr double kInvPhi = 0.6180339887498949;  // (sqrt(5) - 1) / 2
  double c = b - kInvPhi * (b - a);
  double d = a + kInvPhi * (b - a);
  double fc = distance2(c);
  double fd = distance2(d);
  for (int i = 0; i < NearestPathSearch::kRefineIterations; ++i) {
    if (fc < fd) {
      b = d;
      d = c;
      fd = fc;
      c = b - kInvPhi * (b - a);
      fc = distance2(c);
    } else {
      a = c;
      c = d;
      fc = fd;
      d = a + kInvPhi * (b - a);
      fd = distance2(d);
    }
  }
  if (f_lo <= best + rounding(p_lo)) return lo;
  if (f_hi <= best + rounding(p_hi)) return hi;
  return best_u;
}

}  // namespace bead::engine
