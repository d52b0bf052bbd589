#include "engine/analysis/reach_workspace.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "engine/device/workspace.hpp"

namespace bead::engine {
namespace {

// Points on the surface of the ellipsoid centred at `centre` with semi-axes `semi` along the
// columns of `axes`: every sign combination of a grid on one octant, so that the points' mean
// is the centre and their principal directions are the ellipsoid's axes; the six ends of the
// axes are among them, so that the farthest extent along each axis is its semi-axis.
std::vector<Eigen::Vector3d> ellipsoid_points(
    const Eigen::Vector3d& centre, const Eigen::Vector3d& semi,
    const Eigen::Matrix3d& axes = Eigen::Matrix3d::Identity()) {
  std::vector<Eigen::Vector3d> unit;  // on the unit sphere, in the ellipsoid's axes
  for (int i = 0; i < 3; ++i) {
    Eigen::Vector3d e = Eigen::Vector3d::Zero();
    e[i] = 1.0;
    unit.push_back(e);
    unit.push_back(-e);
  }
  for (double polar : {0.3, 0.7, 1.1}) {       // from +z, radians
    for (double azimuth : {0.25, 0.8, 1.3}) {  // from +x, within the octant
      const Eigen::Vector3d base(std::sin(polar) * std::cos(azimuth),
                                 std::sin(polar) * std::sin(azimuth), std::cos(polar));
      for (int signs = 0; signs < 8; ++signs) {
        unit.emplace_back((signs & 1) ? -base.x() : base.x(), (signs & 2) ? -base.y() : base.y(),
                          (signs & 4) ? -base.z() : base.z());
      }
    }
  }
  std::vector<Eigen::Vector3d> points;
  for (const auto& u : unit) points.push_back(centre + axes * u.cwiseProduct(semi));
  return points;
}

// Widest along y, then x, then z (the order the fit gives them in).
const Eigen::Vector3d kCentre(0.02, -0.01, 0.03);
const Eigen::Vector3d kSemiXyz(0.09, 0.12, 0.05);

ReachWorkspace fitted(const std::vector<Eigen::Vector3d>& points) {
  auto w = fit_reach_workspace(points, RobotConfig{});
  EXPECT_TRUE(w.ok()) << (w.ok() ? "" : w.error().message);
  return w.ok() ? *w : ReachWorkspace{};
}

bool mentions(const Error& e, const std::string& phrase) {
  return e.message.find(phrase) != std::string::npos;
}

TEST(ReachWorkspace, FitOfAnAxisAlignedEllipsoidRecoversItsCentreAxesAndSemiAxes) {
  const auto points = ellipsoid_points(kCentre, kSemiXyz);
  ASSERT_GE(points.size(), 20u);
  const ReachWorkspace w = fitted(points);
  EXPECT_NEAR((w.centre - kCentre).norm(), 0.0, 1e-12);
  // Widest first: y (0.12), x (0.09), z (0.05).
  EXPECT_NEAR(w.semi_axes_m[0], 0.12, 1e-9);
  EXPECT_NEAR(w.semi_axes_m[1], 0.09, 1e-9);
  EXPECT_NEAR(w.semi_axes_m[2], 0.05, 1e-9);
  EXPECT_NEAR((w.axes.col(0) - Eigen::Vector3d::UnitY()).norm(), 0.0, 1e-9) << w.axes;
  EXPECT_NEAR((w.axes.col(1) - Eigen::Vector3d::UnitX()).norm(), 0.0, 1e-9) << w.axes;
  EXPECT_NEAR((w.axes.col(2) - Eigen::Vector3d::UnitZ()).norm(), 0.0, 1e-9) << w.axes;
}

TEST(ReachWorkspace, AxesAreOrthonormalWithTheirLargestComponentPositive) {
  // The same ellipsoid turned 30 degrees about z (and 10 about x): the widest axis, y turned,
  // is (-0.5, 0.87, ...) with its largest component, y, positive.
  const Eigen::Matrix3d turn =
      (Eigen::AngleAxisd(std::numbers::pi / 6.0, Eigen::Vector3d::UnitZ()) *
       Eigen::AngleAxisd(std::numbers::pi / 18.0, Eigen::Vector3d::UnitX()))
          .toRotationMatrix();
  const ReachWorkspace w = fitted(ellipsoid_points(kCentre, kSemiXyz, turn));
  EXPECT_NEAR((w.centre - kCentre).norm(), 0.0, 1e-12);
  EXPECT_NEAR(w.semi_axes_m[0], 0.12, 1e-9);
  EXPECT_NEAR(w.semi_axes_m[1], 0.09, 1e-9);
  EXPECT_NEAR(w.semi_axes_m[2], 0.05, 1e-9);
  EXPECT_NEAR((w.axes.transpose() * w.axes - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-9);
  const Eigen::Vector3d expected[3] = {turn.col(1), turn.col(0), turn.col(2)};
  for (int i = 0; i < 3; ++i) {
    Eigen::Index largest = 0;
    w.axes.col(i).cwiseAbs().maxCoeff(&largest);
    EXPECT_GT(w.axes(largest, i), 0.0) << "axis " << i << "\n" << w.axes;
    // The expected direction with the same sign rule.
    Eigen::Vector3d e = expected[i];
    Eigen::Index e_largest = 0;
    e.cwiseAbs().maxCoeff(&e_largest);
    if (e[e_largest] < 0.0) e = -e;
    EXPECT_NEAR((w.axes.col(i) - e).norm(), 0.0, 1e-9) << "axis " << i << "\n" << w.axes;
  }
  EXPECT_GT(w.axes(1, 0), 0.8);   // the widest is mostly y ...
  EXPECT_LT(w.axes(0, 0), -0.4);  // ... turned toward -x

  // Negating every point's offset gives the same ellipsoid, and the same axes (not negated).
  std::vector<Eigen::Vector3d> mirrored;
  for (const auto& p : ellipsoid_points(kCentre, kSemiXyz, turn))
    mirrored.push_back(2.0 * kCentre - p);
  const ReachWorkspace m = fitted(mirrored);
  EXPECT_NEAR((m.axes - w.axes).norm(), 0.0, 1e-9);
}

TEST(ReachWorkspace, AFlatCalibrationGetsTheSmallestSemiAxisInItsFlatDirection) {
  std::vector<Eigen::Vector3d> flat;
  for (const auto& p : ellipsoid_points(kCentre, kSemiXyz)) flat.emplace_back(p.x(), p.y(), 0.0);
  const ReachWorkspace w = fitted(flat);
  EXPECT_NEAR(w.semi_axes_m[0], 0.12, 1e-9);
  EXPECT_NEAR(w.semi_axes_m[1], 0.09, 1e-9);
  EXPECT_DOUBLE_EQ(w.semi_axes_m[2], ReachCalibrationLimits{}.min_semi_axis_m);
  EXPECT_NEAR(std::abs(w.axes(2, 2)), 1.0, 1e-9);
}

TEST(ReachWorkspace, ReachAlongAnAxisIsItsSemiAxisAndAlongADiagonalTheEllipsoidsRadius) {
  const ReachWorkspace w = fitted(ellipsoid_points(kCentre, kSemiXyz));
  EXPECT_NEAR(w.reach_along(Eigen::Vector3d::UnitX()), 0.09, 1e-9);
  EXPECT_NEAR(w.reach_along(-Eigen::Vector3d::UnitX()), 0.09, 1e-9);
  EXPECT_NEAR(w.reach_along(Eigen::Vector3d::UnitY()), 0.12, 1e-9);
  EXPECT_NEAR(w.reach_along(Eigen::Vector3d(0, -3.0, 0)), 0.12, 1e-9);  // any length
  EXPECT_NEAR(w.reach_along(Eigen::Vector3d::UnitZ()), 0.05, 1e-9);
  // r(d) = 1 / sqrt(sum (d_i / a_i)^2) for unit d.
  const Eigen::Vector3d diagonal = Eigen::Vector3d(1.0, 1.0, 0.0).normalized();
  const double expected = 1.0 / std::sqrt(0.5 / (0.09 * 0.09) + 0.5 / (0.12 * 0.12));
  EXPECT_NEAR(w.reach_along(diagonal), expected, 1e-9);
  EXPECT_NEAR(w.reach_along(10.0 * diagonal), expected, 1e-9);
  const Eigen::Vector3d d3 = Eigen::Vector3d(-1.0, 2.0, 0.5).normalized();
  const double r3 = 1.0 / std::sqrt(std::pow(d3.x() / 0.09, 2) + std::pow(d3.y() / 0.12, 2) +
                                    std::pow(d3.z() / 0.05, 2));
  EXPECT_NEAR(w.reach_along(d3), r3, 1e-9);
  // The point reached lies on the surface: sum (q_i / a_i)^2 = 1.
  const Eigen::Vector3d q = w.reach_along(d3) * d3;
  EXPECT_NEAR(std::pow(q.x() / 0.09, 2) + std::pow(q.y() / 0.12, 2) + std::pow(q.z() / 0.05, 2),
              1.0, 1e-9);
  EXPECT_EQ(w.reach_along(Eigen::Vector3d::Zero()), 0.0);
}

TEST(ReachWorkspace, BeyondByIsZeroInsideAndTheDistancePastTheSurfaceOutside) {
  const ReachWorkspace w = fitted(ellipsoid_points(kCentre, kSemiXyz));
  EXPECT_EQ(w.beyond_by(kCentre), 0.0);
  EXPECT_EQ(w.beyond_by(kCentre + Eigen::Vector3d(0.08, 0, 0)), 0.0);
  EXPECT_EQ(w.beyond_by(kCentre + Eigen::Vector3d(0, -0.11, 0.0)), 0.0);
  EXPECT_NEAR(w.beyond_by(kCentre + Eigen::Vector3d(0.09, 0, 0)), 0.0, 1e-9);  // on it
  EXPECT_NEAR(w.beyond_by(kCentre + Eigen::Vector3d(0.12, 0, 0)), 0.03, 1e-9);
  EXPECT_NEAR(w.beyond_by(kCentre + Eigen::Vector3d(0, 0, -0.08)), 0.03, 1e-9);
  const Eigen::Vector3d diagonal = Eigen::Vector3d(1.0, 1.0, 0.0).normalized();
  const double r = w.reach_along(diagonal);
  EXPECT_NEAR(w.beyond_by(kCentre + (r + 0.04) * diagonal), 0.04, 1e-9);
  EXPECT_EQ(w.beyond_by(kCentre + 0.5 * r * diagonal), 0.0);
  // The fitted points themselves are on or inside.
  for (const auto& p : ellipsoid_points(kCentre, kSemiXyz)) EXPECT_LT(w.beyond_by(p), 1e-9);
}

TEST(ReachWorkspace, TooFewPointsAreRefused) {
  auto points = ellipsoid_points(kCentre, kSemiXyz);
  points.resize(19);
  auto w = fit_reach_workspace(points, RobotConfig{});
  ASSERT_FALSE(w.ok());
  EXPECT_EQ(w.error().code, ErrorCode::invalid_field);
  EXPECT_EQ(w.error().field, "points");
  EXPECT_TRUE(mentions(w.error(), "at least 20")) << w.error().message;
  EXPECT_TRUE(mentions(w.error(), "got 19")) << w.error().message;
  points.resize(20);
  EXPECT_TRUE(fit_reach_workspace(points, RobotConfig{}).ok());
  EXPECT_FALSE(fit_reach_workspace({}, RobotConfig{}).ok());

  ReachCalibrationLimits fewer;
  fewer.min_points = 10;
  points.resize(10);
  EXPECT_TRUE(fit_reach_workspace(points, RobotConfig{}, fewer).ok());
}

TEST(ReachWorkspace, APointOutsideTheRobotsWorkspaceIsNamedWithItsLimit) {
  auto points = ellipsoid_points(kCentre, kSemiXyz);
  points[7] = Eigen::Vector3d(0.0, 0.0, 0.3);  // above the vertical travel (0.2 m)
  auto high = fit_reach_workspace(points, RobotConfig{});
  ASSERT_FALSE(high.ok());
  EXPECT_EQ(high.error().code, ErrorCode::invalid_field);
  EXPECT_EQ(high.error().field, "points[7]");
  EXPECT_TRUE(mentions(high.error(), "point 7")) << high.error().message;
  EXPECT_TRUE(mentions(high.error(), "above the centre")) << high.error().message;

  points = ellipsoid_points(kCentre, kSemiXyz);
  points[22] = Eigen::Vector3d(-0.3, 0.0, 0.0);  // 0.76 m from the column: past its reach
  auto far = fit_reach_workspace(points, RobotConfig{});
  ASSERT_FALSE(far.ok());
  EXPECT_EQ(far.error().field, "points[22]");
  EXPECT_TRUE(mentions(far.error(), "column axis")) << far.error().message;

  points = ellipsoid_points(kCentre, kSemiXyz);
  points[0] = Eigen::Vector3d(0.0, std::nan(""), 0.0);
  auto nan = fit_reach_workspace(points, RobotConfig{});
  ASSERT_FALSE(nan.ok());
  EXPECT_EQ(nan.error().field, "points[0]");
  EXPECT_TRUE(mentions(nan.error(), "finite")) << nan.error().message;
}

TEST(ReachWorkspace, PointsSpanningTooLittleAreRefused) {
  // 4 cm wide: the widest direction is short of 5 cm.
  auto small = fit_reach_workspace(ellipsoid_points(kCentre, Eigen::Vector3d(0.015, 0.02, 0.01)),
                                   RobotConfig{});
  ASSERT_FALSE(small.ok());
  EXPECT_EQ(small.error().code, ErrorCode::invalid_field);
  EXPECT_EQ(small.error().field, "points");
  EXPECT_TRUE(mentions(small.error(), "span only 4.0 cm")) << small.error().message;
  EXPECT_TRUE(mentions(small.error(), "widest")) << small.error().message;

  // A line-like calibration: 24 cm one way, 4 cm the other.
  auto narrow = fit_reach_workspace(ellipsoid_points(kCentre, Eigen::Vector3d(0.02, 0.12, 0.01)),
                                    RobotConfig{});
  ASSERT_FALSE(narrow.ok());
  EXPECT_EQ(narrow.error().field, "points");
  EXPECT_TRUE(mentions(narrow.error(), "span only 4.0 cm")) << narrow.error().message;
  EXPECT_TRUE(mentions(narrow.error(), "second-widest")) << narrow.error().message;

  // Exactly at the limit in the second direction (5 cm) is enough.
  EXPECT_TRUE(fit_reach_workspace(ellipsoid_points(kCentre, Eigen::Vector3d(0.0251, 0.12, 0.01)),
                                  RobotConfig{})
                  .ok());
}

TEST(ReachWorkspace, TheSamePointsGiveTheSameWorkspace) {
  // Irregular points: a turned ellipsoid, jittered deterministically.
  const Eigen::Matrix3d turn =
      Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  auto points = ellipsoid_points(kCentre, kSemiXyz, turn);
  for (std::size_t i = 0; i < points.size(); ++i) {
    const double k = static_cast<double>(i);
    points[i] += 0.003 * Eigen::Vector3d(std::sin(1.7 * k), std::cos(2.3 * k), std::sin(0.9 * k));
  }
  auto a = fit_reach_workspace(points, RobotConfig{});
  auto b = fit_reach_workspace(points, RobotConfig{});
  ASSERT_TRUE(a.ok()) << a.error().message;
  ASSERT_TRUE(b.ok());
  EXPECT_EQ(a->centre, b->centre);
  EXPECT_EQ(a->axes, b->axes);
  EXPECT_EQ(a->semi_axes_m, b->semi_axes_m);
  // Widest first, and every point within the fitted box of semi-axes.
  EXPECT_GE(a->semi_axes_m[0], a->semi_axes_m[1]);
  for (const auto& p : points) {
    const Eigen::Vector3d q = a->axes.transpose() * (p - a->centre);
    for (int i = 0; i < 3; ++i) EXPECT_LE(std::abs(q[i]), a->semi_axes_m[i] + 1e-12);
  }
}

TEST(ReachWorkspace, TheNominalWorkspaceStaysInsideTheRobotsWithAMargin) {
  const RobotConfig robot;
  const ReachWorkspace w = nominal_reach_workspace(robot);
  EXPECT_NEAR((w.axes.transpose() * w.axes - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-12);
  for (int i = 0; i < 3; ++i) EXPECT_GT(w.semi_axes_m[i], 0.05) << i;
  EXPECT_TRUE(workspace_violation(robot, w.centre, 0.01).empty());
  // Directions spread over the sphere (a Fibonacci lattice), and the six axis ends.
  std::vector<Eigen::Vector3d> directions = {Eigen::Vector3d::UnitX(), -Eigen::Vector3d::UnitX(),
                                             Eigen::Vector3d::UnitY(), -Eigen::Vector3d::UnitY(),
                                             Eigen::Vector3d::UnitZ(), -Eigen::Vector3d::UnitZ()};
  constexpr int kN = 4000;
  const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < kN; ++i) {
    const double z = 1.0 - 2.0 * (i + 0.5) / kN;
    const double r = std::sqrt(1.0 - z * z);
    directions.emplace_back(r * std::cos(golden * i), r * std::sin(golden * i), z);
  }
  int outside = 0;
  for (const auto& d : directions) {
    const Eigen::Vector3d p = w.centre + w.reach_along(d) * d;
    const std::string violation = workspace_violation(robot, p, 0.01);
    if (!violation.empty() && ++outside <= 5)
      ADD_FAILURE() << "(" << p.transpose() << ") " << violation;
  }
  EXPECT_EQ(outside, 0);
}

}  // namespace
}  // namespace bead::engine
