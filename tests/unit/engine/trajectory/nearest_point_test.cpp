#include "engine/trajectory/nearest_point.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

#include "allocation_counter.hpp"
#include "engine/trajectory/trajectory.hpp"
#include "spec_builders.hpp"

namespace bead::engine {
namespace {

const Eigen::Vector3d kA(0.05, -0.1, 0.02);
const Eigen::Vector3d kB(-0.12, 0.15, 0.1);

// A unit vector perpendicular to B - A.
Eigen::Vector3d across() {
  const Eigen::Vector3d along = (kB - kA).normalized();
  return along.cross(Eigen::Vector3d::UnitZ()).normalized();
}

Trajectory up_and_over(const Eigen::Vector3d& from, const Eigen::Vector3d& to, double duration_s,
                       double height_m) {
  TrajectorySpec s = spec_builders::movement(TrajectoryKind::up_and_over, from, to, duration_s);
  s.height_m = height_m;
  auto r = Trajectory::build(s);
  EXPECT_TRUE(r.ok()) << r.error().message;
  return r.ok() ? *r : Trajectory();
}

struct Nearest {
  const Trajectory& traj;
  double operator()(const Eigen::Vector3d& point, double hint, double window) const {
    return nearest_path_parameter([this](double u) { return traj.at(u).position; },
                                  traj.duration_s(), point, hint, window);
  }
  double distance(double u, const Eigen::Vector3d& point) const {
    return (traj.at(u).position - point).norm();
  }
};

TEST(NearestPathParameter, FindsTheFootOfThePerpendicularOnAStraightLine) {
  const Trajectory line = Trajectory::min_jerk(kA, kB, 2.0);
  const Nearest nearest{line};
  for (const double fraction : {0.03, 0.1, 0.37, 0.5, 0.83, 0.99}) {
    const Eigen::Vector3d foot = kA + fraction * (kB - kA);
    const Eigen::Vector3d point = foot + 0.04 * across();
    for (const double window : {2.0, 0.5}) {
      const double u = nearest(point, 1.0, window);
      if (window == 0.5 && (fraction < 0.25 || fraction > 0.75)) {
        continue;  // the foot lies outside this window
      }
      EXPECT_LT((line.at(u).position - foot).norm(), 1e-6) << fraction << " " << window;
    }
  }
}

TEST(NearestPathParameter, BeyondTheEndGivesTheDurationAndBeforeTheStartZero) {
  const Trajectory line = Trajectory::min_jerk(kA, kB, 2.0);
  const Nearest nearest{line};
  const Eigen::Vector3d along = (kB - kA).normalized();
  const Eigen::Vector3d beyond = kB + 0.05 * along + 0.02 * across();
  EXPECT_EQ(nearest(beyond, 1.6, 0.5), 2.0);
  EXPECT_EQ(nearest(beyond, 1.0, 5.0), 2.0);
  const Eigen::Vector3d before = kA - 0.05 * along - 0.02 * across();
  EXPECT_EQ(nearest(before, 0.3, 0.5), 0.0);
  EXPECT_EQ(nearest(before, 1.0, 5.0), 0.0);
}

TEST(NearestPathParameter, NoDenseSampleOfAnUpAndOverCurveInTheWindowIsNearer) {
  const Trajectory curve = up_and_over(kA, kB, 1.5, 0.08);
  const Nearest nearest{curve};
  const Eigen::Vector3d offsets[] = {Eigen::Vector3d(0.0, 0.0, 0.03),
                                     Eigen::Vector3d(0.02, -0.01, -0.02),
                                     Eigen::Vector3d(-0.05, 0.04, 0.0), Eigen::Vector3d::Zero()};
  for (const double at : {0.0, 0.2, 0.55, 0.75, 1.1, 1.5}) {
    for (const Eigen::Vector3d& offset : offsets) {
      const Eigen::Vector3d point = curve.at(at).position + offset;
      for (const double hint : {0.1, 0.7, 1.3}) {
        for (const double window : {0.15, 0.4, 2.0}) {
          const double u = nearest(point, hint, window);
          const double lo = std::max(0.0, hint - window);
          const double hi = std::min(1.5, hint + window);
          ASSERT_GE(u, lo);
          ASSERT_LE(u, hi);
          double dense = std::numeric_limits<double>::infinity();
          for (int i = 0; i <= 2000; ++i) {
            dense = std::min(dense, nearest.distance(lo + (hi - lo) * i / 2000.0, point));
          }
          EXPECT_LE(nearest.distance(u, point), dense + 1e-6)
              << "at " << at << " hint " << hint << " window " << window;
        }
      }
    }
  }
}

TEST(NearestPathParameter, TheWindowRestrictsTheSearch) {
  // Up, over a short step and back down: the end is 1 cm from the start.
  const Eigen::Vector3d step(0.01, 0.0, 0.0);
  const Trajectory lift = up_and_over(kA, kA + step, 2.0, 0.1);
  const Nearest nearest{lift};
  const Eigen::Vector3d point = kA + step;  // on the path at its end
  const double near_start = nearest(point, 0.05, 0.2);
  EXPECT_LE(near_start, 0.25);
  EXPECT_LT(nearest.distance(near_start, point), 0.0101);
  EXPECT_GT(nearest.distance(near_start, point), 0.009);
  EXPECT_EQ(nearest(point, 1.9, 0.2), 2.0);
  EXPECT_EQ(nearest(point, 0.05, 2.0), 2.0);  // a wide window does find the end

  // Along a straight line toward a point near its end, progress stops at the window's edge.
  const Trajectory line = Trajectory::min_jerk(kA, kB, 2.0);
  EXPECT_DOUBLE_EQ(Nearest{line}(kA + 0.9 * (kB - kA), 0.1, 0.2), 0.3);
}

TEST(NearestPathParameter, DegenerateArguments) {
  const Trajectory line = Trajectory::min_jerk(kA, kB, 2.0);
  const auto position = [&line](double u) { return line.at(u).position; };
  const Eigen::Vector3d point = kA + 0.5 * (kB - kA);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(nearest_path_parameter(position, 0.0, point, 0.5, 1.0), 0.0);
  EXPECT_EQ(nearest_path_parameter(position, -1.0, point, 0.5, 1.0), 0.0);
  EXPECT_EQ(nearest_path_parameter(position, nan, point, 0.5, 1.0), 0.0);
  EXPECT_EQ(nearest_path_parameter(position, 2.0, point, 0.7, 0.0), 0.7);
  EXPECT_EQ(nearest_path_parameter(position, 2.0, point, 0.7, -1.0), 0.7);
  EXPECT_EQ(nearest_path_parameter(position, 2.0, point, 0.7, nan), 0.7);
  EXPECT_EQ(nearest_path_parameter(position, 2.0, point, 5.0, 0.0), 2.0);  // hint clamped
  EXPECT_EQ(nearest_path_parameter(position, 2.0, point, -5.0, 0.0), 0.0);
  const double from_nan = nearest_path_parameter(position, 2.0, point, nan, 0.3);
  EXPECT_GE(from_nan, 0.0);
  EXPECT_LE(from_nan, 0.3);
  // A NaN point gives a parameter in the window rather than NaN.
  const double lost =
      nearest_path_parameter(position, 2.0, Eigen::Vector3d(nan, 0.0, 0.0), 1.0, 0.5);
  EXPECT_GE(lost, 0.5);
  EXPECT_LE(lost, 1.5);
}

TEST(NearestPathParameter, AllocatesNothing) {
  const Trajectory curve = up_and_over(kA, kB, 1.5, 0.08);
  const auto position = [&curve](double u) { return curve.at(u).position; };
  double sum = 0.0;
  long allocations = -1;
  {
    const bead::testing::ScopedAllocationCount count;
    for (int i = 0; i < 1000; ++i) {
      const double t = 1.5 * i / 1000.0;
      const Eigen::Vector3d point = curve.at(t).position + Eigen::Vector3d(0.01, 0.0, 0.01);
      sum += nearest_path_parameter(position, 1.5, point, t, 0.2);
    }
    allocations = count.count();
  }
  EXPECT_EQ(allocations, 0);
  EXPECT_GT(sum, 0.0);
}

}  // namespace
}  // namespace bead::engine
