#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <vector>

namespace bead::engine {

// The distance of successive points to a polyline, for points that move along it (a hand along
// a planned or a model path): each searched near the segment nearest the point before, and
// every kWideSearchEvery points over a wide window, so a local minimum is left; the first over
// every segment. `points` (at least 2) must outlive it.
class PolylineDistance {
 public:
  explicit PolylineDistance(const std::vector<Eigen::Vector3d>& points) : points_(points) {}

  double next(const Eigen::Vector3d& p);

  static constexpr std::size_t kSearchSegments = 3;
  static constexpr std::size_t kWideSearchEvery = 64;
  static constexpr std::size_t kWideSearchSegments = 64;

 private:
  const std::vector<Eigen::Vector3d>& points_;
  std::size_t hint_ = static_cast<std::size_t>(-1);  // past the end: search every segment
  std::size_t count_ = 0;
};

}  // namespace bead::engine
