#include "engine/analysis/polyline_distance.hpp"

#include <algorithm>
#include <limits>

namespace bead::engine {

double PolylineDistance::next(const Eigen::Vector3d& p) {
  const std::size_t window =
      count_++ % kWideSearchEvery == 0 ? kWideSearchSegments : kSearchSegments;
  const std::size_t segments = points_.size() - 1;
  const bool all = hint_ >= segments;
  const std::size_t lo = all || hint_ < window ? 0 : hint_ - window;
  const std::size_t hi = all ? segments : std::min(segments, hint_ + window + 1);
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = lo; i < hi; ++i) {
    const Eigen::Vector3d a = points_[i], ab = points_[i + 1] - a;
    const double length2 = ab.squaredNorm();
    const double s = length2 > 0.0 ? std::clamp((p - a).dot(ab) / length2, 0.0, 1.0) : 0.0;
    const double d = (a + s * ab - p).norm();
    if (d < best) {
      best = d;
      hint_ = i;
    }
  }
  return best;
}

}  // namespace bead::engine
