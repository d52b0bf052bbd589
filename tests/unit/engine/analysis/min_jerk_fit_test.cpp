#include "engine/analysis/min_jerk_fit.hpp"

#include <gtest/gtest.h>

#include <algorithm>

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

TEST(MinJerkFit, NoSpanGivesNoModel) {
  const SampledPath path = reach();
  const MinJerkFit fit = fit_min_jerk(path, 500, 500);
  EXPECT_EQ(fit.model.duration_s(), 0.0);
  EXPECT_EQ(fit.residual_area_m2, 0.0);
  EXPECT_FALSE(fit.adequate);
}

}  // namespace
}  // namespace bead::engine
