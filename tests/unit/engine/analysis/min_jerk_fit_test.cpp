#include "engine/analysis/min_jerk_fit.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "engine/trajectory/trajectory.hpp"

namespace bead::engine {
namespace {

// A rest-to-rest minimum-jerk reach of 0.15 m in 1 s at 1 kHz, from t0_s = 2 with 0.2 s of rest
// before it.
SampledPath reach() {
  const Trajectory r = Trajectory::min_jerk(Eigen::Vector3d::Zero(), {0.15, 0.05, 0}, 1.0);
  SampledPath path;
  path.t0_s = 2.0;
  path.dt_s = 0.001;
  for (int k = 0; k <= 1400; ++k) path.positions.push_back(r.at(k * 0.001 - 0.2).position);
  return path;
}

TEST(MinJerkFit, TheModelRunsFromSampleFromToSampleTo) {
  const SampledPath path = reach();
  const MinJerkFit fit = fit_min_jerk(path, 250, 1150);
  EXPECT_TRUE(fit.adequate);
  EXPECT_LT(fit.residual_area_m2, 1e-5);
  // The model is the one the residual was measured against: on t in [0, 0.9 s] from sample 250.
  EXPECT_NEAR(fit.model.duration_s(), 0.9, 1e-12);
  EXPECT_LT((fit.model.at(0.0).position - path.positions[250]).norm(), 1e-12);
  EXPECT_LT((fit.model.at(fit.model.duration_s()).position - path.positions[1150]).norm(), 1e-12);
  double max = 0.0;
  for (std::size_t k = 250; k <= 1150; ++k) {
    const double t = static_cast<double>(k - 250) * path.dt_s;
    max = std::max(max, (fit.model.at(t).position - path.positions[k]).norm());
  }
  EXPECT_DOUBLE_EQ(max, fit.max_distance_m);
}

// The same straight reach with its timing warped (u = t + 0.1 sin 2πt, rest to rest still): on
// the model's path throughout, but early then late. Time-matched, that is a residual;
// path-matched, nearly none.
TEST(MinJerkFit, AHandOnTheModelsPathButOffItsTimingHasAPathMatchedResidualNearZero) {
  const Trajectory r = Trajectory::min_jerk(Eigen::Vector3d::Zero(), {0.15, 0.05, 0}, 1.0);
  SampledPath warped;
  warped.dt_s = 0.001;
  for (int k = 0; k <= 1000; ++k) {
    const double t = k * 0.001;
    warped.positions.push_back(r.at(t + 0.1 * std::sin(2.0 * M_PI * t)).position);
  }
  const MinJerkFit fit = fit_min_jerk(warped, 0, 1000);
  EXPECT_GT(fit.residual_area_m2, 1e-4);
  EXPECT_GT(fit.residual_area_m2, 100.0 * fit.path_residual_area_m2);
  EXPECT_LT(fit.path_residual_area_m2, 1e-6);
  EXPECT_TRUE(fit.path_adequate);
  // A minimum-jerk hand: both readings agree it fits.
  const MinJerkFit same = fit_min_jerk(reach(), 250, 1150);
  EXPECT_LE(same.path_residual_area_m2, same.residual_area_m2 + 1e-15);
  EXPECT_TRUE(same.adequate && same.path_adequate);
}

TEST(MinJerkFit, NoSpanGivesNoModel) {
  const SampledPath path = reach();
  const MinJerkFit fit = fit_min_jerk(path, 500, 500);
  EXPECT_EQ(fit.model.duration_s(), 0.0);
  EXPECT_EQ(fit.residual_area_m2, 0.0);
  EXPECT_FALSE(fit.adequate);
}

}  // namespace
}  // namespace bead::engine
