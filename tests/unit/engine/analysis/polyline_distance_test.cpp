#include "engine/analysis/polyline_distance.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace bead::engine {
namespace {

TEST(PolylineDistance, PointsAlongAnArcAreMeasuredToTheirNearestSegment) {
  std::vector<Eigen::Vector3d> arc;
  for (int i = 0; i <= 200; ++i) {
    const double a = M_PI * i / 200.0;
    arc.emplace_back(std::cos(a), std::sin(a), 0.0);
  }
  PolylineDistance to_arc(arc);
  for (int i = 0; i <= 100; ++i) {
    const double a = M_PI * i / 100.0;
    // 1 cm outside the unit half circle (its chords lie just inside it).
    const double d = to_arc.next(Eigen::Vector3d(1.01 * std::cos(a), 1.01 * std::sin(a), 0.0));
    EXPECT_NEAR(d, 0.01, 2e-4) << "point " << i;
  }
}

TEST(PolylineDistance, TheFirstPointSearchesTheWholePathAndLaterOnesFollowAlongIt) {
  const std::vector<Eigen::Vector3d> line = [] {
    std::vector<Eigen::Vector3d> p;
    for (int i = 0; i <= 1000; ++i) p.emplace_back(i * 0.001, 0.0, 0.0);
    return p;
  }();
  PolylineDistance to_line(line);
  EXPECT_NEAR(to_line.next({0.9, 0.02, 0.0}), 0.02, 1e-12) << "far along at the start";
  // A point that jumps back is followed there over the next points (a few segments each, more
  // at each wide search), not at once.
  EXPECT_GT(to_line.next({0.1, 0.0, 0.0}), 0.5);
  double d = 1.0;
  for (int k = 0; k < 400; ++k) d = to_line.next({0.1, 0.0, 0.0});
  EXPECT_NEAR(d, 0.0, 1e-12);
}

}  // namespace
}  // namespace bead::engine
