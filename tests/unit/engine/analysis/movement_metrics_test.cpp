#include "engine/analysis/movement_metrics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace bead::engine {
namespace {

constexpr double kDt = 0.001;

// Samples p(t) at 1 kHz from t = 0 to t_end.
template <class F>
SampledPath sample(F p, double t_end) {
  SampledPath path;
  path.dt_s = kDt;
  const auto n = static_cast<std::size_t>(std::llround(t_end / kDt));
  for (std::size_t k = 0; k <= n; ++k) path.positions.push_back(p(static_cast<double>(k) * kDt));
  return path;
}

// A rest-to-rest minimum-jerk reach of 0.15 m in 1 s, with 0.2 s of rest before and after.
const Trajectory kReach = Trajectory::min_jerk(Eigen::Vector3d::Zero(), {0.15, 0, 0}, 1.0);
SampledPath min_jerk_reach() {
  return sample([](double t) { return kReach.at(t - 0.2).position; }, 1.4);
}

TEST(MovementMetrics, AMinimumJerkReachIsOneAdequateSubMovement) {
  MovementContext context;
  context.cue_s = 0.05;
  context.target = Eigen::Vector3d(0.15, 0, 0);
  auto m = analyze_movement(min_jerk_reach(), context);
  ASSERT_TRUE(m.ok()) << m.error().message;
  EXPECT_EQ(m->speed_peaks, 1);
  EXPECT_NEAR(m->path_length_ratio, 1.0, 1e-9);
  EXPECT_TRUE(m->min_jerk_fit.adequate);
  // Not exactly zero: the boundary velocity and acceleration come from a parabola fitted over
  // +-25 ms; still 1000 times below the adequacy limit.
  EXPECT_LT(m->min_jerk_fit.residual_area_m2, 5e-6);
  // No distinct PMV for one sub-movement, rest to rest: the point is the offset.
  EXPECT_DOUBLE_EQ(m->pmv.time_s, m->offset_s);
  EXPECT_FALSE(m->pmv.distinct);
  // Fligge eq 3: speed 30 e^2 (1 - e)^2 D / T crosses 5% of its peak (1.875 D / T) at
  // e = 0.0594 and 0.9406.
  EXPECT_NEAR(m->onset_s, 0.2 + 0.0594, 0.002);
  EXPECT_NEAR(m->offset_s, 0.2 + 0.9406, 0.002);
  EXPECT_NEAR(m->peak_speed_m_per_s, 1.875 * 0.15, 1e-4);
  EXPECT_NEAR(m->peak_speed_time_s, 0.7, 0.001);
  ASSERT_TRUE(m->reaction_time_s.has_value());
  EXPECT_NEAR(*m->reaction_time_s, m->onset_s - 0.05, 1e-12);
  ASSERT_TRUE(m->endpoint_error_m.has_value());
  EXPECT_LT(*m->endpoint_error_m, 0.001);
  EXPECT_FALSE(m->max_deviation_m.has_value());
  // The mean of 30 e^2 (1 - e)^2 over the span (0.9958 / 0.8812), relative to its peak 1.875.
  EXPECT_NEAR(m->mean_peak_speed_ratio, 0.6027, 0.003);
}

TEST(MovementMetrics, DeviationFromThePlannedPath) {
  MovementContext context;
  context.planned = &kReach;
  auto on_plan = analyze_movement(min_jerk_reach(), context);
  ASSERT_TRUE(on_plan.ok());
  EXPECT_LT(*on_plan->max_deviation_m, 1e-9);
  // The same reach 1 cm to the side.
  auto aside = analyze_movement(
      sample(
          [](double t) {
            return Eigen::Vector3d(kReach.at(t - 0.2).position + Eigen::Vector3d(0, 0.01, 0));
          },
          1.4),
      context);
  ASSERT_TRUE(aside.ok());
  EXPECT_NEAR(*aside->max_deviation_m, 0.01, 1e-9);
  EXPECT_NEAR(*aside->rms_deviation_m, 0.01, 1e-9);
}

TEST(MovementMetrics, TwoSubMovementsHaveTwoPeaksAndThePmvBetweenThem) {
  const Trajectory first = Trajectory::min_jerk(Eigen::Vector3d::Zero(), {0.1, 0, 0}, 0.8);
  const Trajectory second = Trajectory::min_jerk(Eigen::Vector3d::Zero(), {0, 0.08, 0}, 0.7);
  auto m = analyze_movement(
      sample(
          [&](double t) {
            return Eigen::Vector3d(first.at(t - 0.1).position + second.at(t - 0.8).position);
          },
          1.7),
      MovementContext{});
  ASSERT_TRUE(m.ok()) << m.error().message;
  EXPECT_EQ(m->speed_peaks, 2);
  EXPECT_GT(m->pmv.time_s, m->peak_speed_time_s);
  EXPECT_GT(m->pmv.time_s, 0.75);
  EXPECT_LT(m->pmv.time_s, 1.0);
  EXPECT_LT(m->pmv.time_s, m->offset_s);
  EXPECT_TRUE(m->pmv.distinct) << "the speed rises again after it";
  auto single = analyze_movement(min_jerk_reach(), MovementContext{});
  EXPECT_GT(m->min_jerk_fit.residual_area_m2, 10.0 * single->min_jerk_fit.residual_area_m2);
  EXPECT_GT(m->path_length_ratio, 1.1);
}

TEST(MovementMetrics, ACurvedPathIsLongerThanItsChord) {
  // Half a circle of radius 0.05 m, on a minimum-jerk angle profile.
  const Trajectory angle =
      Trajectory::min_jerk(Eigen::Vector3d::Zero(), {std::numbers::pi, 0, 0}, 1.0);
  auto m = analyze_movement(sample(
                                [&](double t) {
                                  const double a = angle.at(t - 0.1).position.x();
                                  return Eigen::Vector3d(0.05 * (1.0 - std::cos(a)),
                                                         0.05 * std::sin(a), 0);
                                },
                                1.2),
                            MovementContext{});
  ASSERT_TRUE(m.ok());
  // Between the 5% crossings the arc is a little shorter than the half circle: still ~pi/2.
  EXPECT_NEAR(m->path_length_ratio, std::numbers::pi / 2.0, 0.05);
  EXPECT_EQ(m->speed_peaks, 1);
}

TEST(MovementMetrics, SmallNoiseAddsNoPeaks) {
  // Deterministic noise of +-0.01 mm on every axis.
  std::uint64_t state = 12345;
  auto noise = [&state]() {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return (static_cast<double>(state >> 11) * 0x1.0p-53 - 0.5) * 2e-5;
  };
  SampledPath path = min_jerk_reach();
  for (auto& p : path.positions) p += Eigen::Vector3d(noise(), noise(), noise());
  auto m = analyze_movement(path, MovementContext{});
  ASSERT_TRUE(m.ok());
  EXPECT_EQ(m->speed_peaks, 1);
  EXPECT_TRUE(m->min_jerk_fit.adequate);
  EXPECT_LT(m->path_length_ratio, 1.1);
}

TEST(MovementMetrics, NoMovementIsAnErrorNotNaN) {
  SampledPath still = sample([](double) { return Eigen::Vector3d(0.1, 0, 0); }, 1.0);
  auto m = analyze_movement(still, MovementContext{});
  ASSERT_FALSE(m.ok());
  EXPECT_EQ(m.error().code, "no_movement");
  EXPECT_NE(m.error().message.find("no movement found"), std::string::npos);
  SampledPath few = sample([](double t) { return Eigen::Vector3d(t, 0, 0); }, 0.003);
  EXPECT_EQ(analyze_movement(few, MovementContext{}).error().code, "no_movement");
}

}  // namespace
}  // namespace bead::engine
