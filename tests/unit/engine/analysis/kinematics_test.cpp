#include "engine/analysis/kinematics.hpp"

#include <gtest/gtest.h>

namespace bead::engine {
namespace {

TEST(Kinematics, CentralDifferencesWithOneSidedEnds) {
  SampledPath path;
  path.dt_s = 0.5;
  for (double x : {0.0, 1.0, 4.0, 9.0}) path.positions.emplace_back(x, 0, 0);
  const auto v = velocities(path);
  ASSERT_EQ(v.size(), 4u);
  EXPECT_DOUBLE_EQ(v[0].x(), 2.0);   // (1 - 0) / 0.5
  EXPECT_DOUBLE_EQ(v[1].x(), 4.0);   // (4 - 0) / 1
  EXPECT_DOUBLE_EQ(v[2].x(), 8.0);   // (9 - 1) / 1
  EXPECT_DOUBLE_EQ(v[3].x(), 10.0);  // (9 - 4) / 0.5
  EXPECT_DOUBLE_EQ(path.time_at(3), 1.5);
}

TEST(Kinematics, SpanPeaksAndPmvOnAHandMadeProfile) {
  // Rest, a peak of 1, a dip to 0.3, a peak of 0.6, rest.
  const std::vector<double> speed = {0, 0.02, 0.5, 1.0, 0.6, 0.3, 0.45, 0.6, 0.2, 0.04, 0};
  const MovementSpan span = movement_span(speed, 0.05);
  EXPECT_EQ(span.onset, 2u);  // 0.02 is below 5% of the peak
  EXPECT_EQ(span.offset, 8u);
  EXPECT_EQ(span.peak, 3u);
  EXPECT_EQ(count_speed_peaks(speed, span, 0.1), 2);
  EXPECT_EQ(count_speed_peaks(speed, span, 0.35), 1);  // the dip of 0.3 is not deep enough
  EXPECT_EQ(point_of_minimal_velocity(speed, span, 0.1), 5u);
  // Without a rise after the minimum the PMV is the offset.
  const std::vector<double> single = {0, 0.5, 1.0, 0.5, 0.1, 0};
  const MovementSpan one = movement_span(single, 0.05);
  EXPECT_EQ(point_of_minimal_velocity(single, one, 0.1), one.offset);
  EXPECT_TRUE(movement_span(std::vector<double>(5, 0.0)).empty());
}

}  // namespace
}  // namespace bead::engine
