#include "engine/therapy/fork_selection.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>
#include <numbers>

#include "allocation_counter.hpp"

namespace bead::engine {
namespace {

const Eigen::Vector3d kStart(0.05, -0.02, 0.01);

// A force of `magnitude` in the x-y plane at `degrees` from +x.
Eigen::Vector3d force_at(double degrees, double magnitude) {
  const double rad = degrees * std::numbers::pi / 180.0;
  return magnitude * Eigen::Vector3d(std::cos(rad), std::sin(rad), 0.0);
}

// Targets 0.1 m from the start in the x-y plane at the given angles from +x.
template <std::size_t N>
std::array<Eigen::Vector3d, N> fan(const std::array<double, N>& degrees) {
  std::array<Eigen::Vector3d, N> out;
  for (std::size_t i = 0; i < N; ++i) out[i] = kStart + force_at(degrees[i], 0.1);
  return out;
}

ForkSelection select(const auto& targets, const Eigen::Vector3d& force, double threshold = 3.0) {
  return select_fork_target(kStart, targets.data(), targets.size(), force, threshold);
}

TEST(ForkSelection, TwoTargetsLeftAndRight) {
  const auto targets = fan<2>({180.0, 0.0});  // P2 left, P3 right
  const ForkSelection right = select(targets, force_at(20.0, 5.0));
  EXPECT_EQ(right.target, 1);
  EXPECT_NEAR(right.cosine, std::cos(20.0 * std::numbers::pi / 180.0), 1e-12);
  const ForkSelection left = select(targets, force_at(150.0, 5.0));
  EXPECT_EQ(left.target, 0);
  EXPECT_NEAR(left.cosine, std::cos(30.0 * std::numbers::pi / 180.0), 1e-12);
}

TEST(ForkSelection, CosineIsEquationTwentyOne) {
  const std::array<Eigen::Vector3d, 2> targets = {kStart + Eigen::Vector3d(0.1, 0.05, 0.02),
                                                  kStart + Eigen::Vector3d(-0.1, 0.0, 0.0)};
  const Eigen::Vector3d force(4.0, 1.0, -2.0);
  const Eigen::Vector3d v = targets[0] - kStart;
  const ForkSelection s = select(targets, force);
  EXPECT_EQ(s.target, 0);
  EXPECT_NEAR(s.cosine, force.dot(v) / (force.norm() * v.norm()), 1e-15);
}

TEST(ForkSelection, ThreeTargetsPickTheLargestCosine) {
  const auto targets = fan<3>({150.0, 90.0, 30.0});
  EXPECT_EQ(select(targets, force_at(160.0, 4.0)).target, 0);
  EXPECT_EQ(select(targets, force_at(100.0, 4.0)).target, 1);
  EXPECT_EQ(select(targets, force_at(70.0, 4.0)).target, 1);
  EXPECT_EQ(select(targets, force_at(-10.0, 4.0)).target, 2);
}

TEST(ForkSelection, FiveTargetsPickTheLargestCosine) {
  const auto targets = fan<5>({0.0, 45.0, 90.0, 135.0, 180.0});
  for (std::int32_t i = 0; i < 5; ++i) {
    const double toward = 45.0 * i + 10.0;  // a little past target i
    const ForkSelection s = select(targets, force_at(toward, 6.0));
    EXPECT_EQ(s.target, i) << toward;
    EXPECT_NEAR(s.cosine, std::cos(10.0 * std::numbers::pi / 180.0), 1e-12);
  }
  // Out of the plane of the fan, toward the middle target.
  const ForkSelection up = select(targets, Eigen::Vector3d(0.0, 1.0, 4.0));
  EXPECT_EQ(up.target, 2);
  EXPECT_NEAR(up.cosine, 1.0 / std::sqrt(17.0), 1e-12);
}

TEST(ForkSelection, TiesGoToTheLowestIndex) {
  const auto targets = fan<3>({180.0, 60.0, -60.0});
  EXPECT_EQ(select(targets, force_at(0.0, 5.0)).target, 1);
  const std::array<Eigen::Vector3d, 2> same = {kStart + Eigen::Vector3d(0.1, 0.0, 0.0),
                                               kStart + Eigen::Vector3d(0.2, 0.0, 0.0)};
  EXPECT_EQ(select(same, force_at(0.0, 5.0)).target, 0);
}

TEST(ForkSelection, ForceBelowTheThresholdSelectsNothing) {
  const auto targets = fan<2>({180.0, 0.0});
  const ForkSelection s = select(targets, force_at(0.0, 2.999), 3.0);
  EXPECT_EQ(s.target, -1);
  EXPECT_EQ(s.cosine, 0.0);
  EXPECT_EQ(select(targets, force_at(0.0, 3.0), 3.0).target, 1);  // at the threshold
}

TEST(ForkSelection, ForcePointingAwayFromEveryTargetSelectsNothing) {
  const auto targets = fan<3>({30.0, 60.0, 90.0});  // all cos < 0 for a force at 240 degrees
  const ForkSelection s = select(targets, force_at(240.0, 10.0));
  EXPECT_EQ(s.target, -1);
  EXPECT_EQ(s.cosine, 0.0);
  // Perpendicular to the only candidates: cos = 0 still selects (Step 3: cos >= 0).
  const std::array<Eigen::Vector3d, 2> sides = {kStart + Eigen::Vector3d(0.0, 0.1, 0.0),
                                                kStart + Eigen::Vector3d(0.0, -0.1, 0.0)};
  const ForkSelection perpendicular = select(sides, Eigen::Vector3d(10.0, 0.0, 0.0));
  EXPECT_EQ(perpendicular.target, 0);
  EXPECT_EQ(perpendicular.cosine, 0.0);
}

TEST(ForkSelection, SingleTargetNeedsTheProjectionAboveTheThreshold) {
  const auto target = fan<1>({0.0});
  // 5 N at 80 degrees: |F| >= 3 N but only 5 cos 80 = 0.87 N toward the target.
  EXPECT_EQ(select(target, force_at(80.0, 5.0), 3.0).target, -1);
  // 5 N at 30 degrees: 4.33 N toward it.
  const ForkSelection s = select(target, force_at(30.0, 5.0), 3.0);
  EXPECT_EQ(s.target, 0);
  EXPECT_NEAR(s.cosine, std::cos(30.0 * std::numbers::pi / 180.0), 1e-12);
  EXPECT_EQ(select(target, force_at(180.0, 5.0), 0.0).target, -1);  // pushing away
}

TEST(ForkSelection, TargetsAtTheStartAreNeverSelected) {
  const std::array<Eigen::Vector3d, 2> targets = {kStart, kStart + Eigen::Vector3d(0.0, 0.1, 0.0)};
  EXPECT_EQ(select(targets, force_at(0.0, 5.0)).target, 1);
  EXPECT_EQ(select(targets, force_at(-90.0, 5.0)).target, -1);
  const std::array<Eigen::Vector3d, 1> only = {kStart};
  EXPECT_EQ(select(only, force_at(0.0, 5.0), 0.0).target, -1);
}

TEST(ForkSelection, NonFiniteOrMissingInputSelectsNothing) {
  const auto targets = fan<2>({180.0, 0.0});
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(select(targets, Eigen::Vector3d(nan, 0.0, 0.0)).target, -1);
  EXPECT_EQ(select(targets, Eigen::Vector3d(inf, 0.0, 0.0)).target, -1);
  EXPECT_EQ(select(targets, force_at(0.0, 5.0), nan).target, -1);
  EXPECT_EQ(select(targets, Eigen::Vector3d::Zero(), 0.0).target, -1);
  EXPECT_EQ(select_fork_target(kStart, nullptr, 2, force_at(0.0, 5.0), 3.0).target, -1);
  EXPECT_EQ(select_fork_target(kStart, targets.data(), 0, force_at(0.0, 5.0), 3.0).target, -1);
  const std::array<Eigen::Vector3d, 2> bad = {Eigen::Vector3d(nan, 0.0, 0.0),
                                              kStart + Eigen::Vector3d(-0.1, 0.0, 0.0)};
  EXPECT_EQ(select(bad, force_at(10.0, 5.0)).target, -1);
  EXPECT_EQ(select(bad, force_at(170.0, 5.0)).target, 1);
}

TEST(ForkSelection, AllocatesNothing) {
  const auto targets = fan<5>({0.0, 45.0, 90.0, 135.0, 180.0});
  std::int64_t sum = 0;
  long allocations = -1;
  {
    const bead::testing::ScopedAllocationCount count;
    for (int i = 0; i < 3600; ++i) {
      sum += select(targets, force_at(0.1 * i, 1.0 + 0.002 * i)).target;
    }
    allocations = count.count();
  }
  EXPECT_EQ(allocations, 0);
  EXPECT_NE(sum, 0);
}

}  // namespace
}  // namespace bead::engine
