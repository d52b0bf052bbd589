// Passive mode end to end on the simulated device: the bead runs a minimum-jerk reach and back,
// the spring-damper (clamped by the safety limits) pulls the limp arm's hand after it.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "engine/control/bead_spring.hpp"
#include "engine/control/safety_limits.hpp"
#include "engine/sim/simulated_haptic_master.hpp"
#include "engine/trajectory/trajectory.hpp"

namespace bead::engine {
namespace {

struct TrackingResult {
  double rms_error_m = 0.0;
  double max_error_m = 0.0;
  double max_coupling_force_n = 0.0;
  unsigned safety_flags = 0;
};

TrackingResult track_there_and_back(const PatientArmConfig& arm) {
  constexpr double kDt = 0.001;
  const Eigen::Vector3d start = Eigen::Vector3d::Zero();
  const Eigen::Vector3d target(0.12, 0.0, 0.0);
  const Trajectory out = Trajectory::min_jerk(start, target, 1.5);
  const Trajectory back = Trajectory::min_jerk(target, start, 1.5);
  const BeadSpringConfig spring;  // 1000 N/m, 40 N s/m
  const SafetyLimits limits = device_safety_limits(RobotConfig{});

  SimulatedHapticMaster device(RobotConfig{}, arm, start);
  device.set_enabled(true);
  TrackingResult r;
  double sum_sq = 0.0;
  const int ticks = 3000;  // 1.5 s out, 1.5 s back
  for (int i = 0; i < ticks; ++i) {
    const double t = i * kDt;
    const TrajectoryPoint bead = t < 1.5 ? out.at(t) : back.at(t - 1.5);
    const DeviceState state = device.read();
    const double e = (device.hand_position() - bead.position).norm();
    sum_sq += e * e;
    r.max_error_m = std::max(r.max_error_m, e);
    r.max_coupling_force_n = std::max(r.max_coupling_force_n, state.interaction_force.norm());
    const SafeCommand cmd =
        apply_safety_limits(limits, state, bead_spring_force(spring, bead, state));
    r.safety_flags |= cmd.flags;
    device.command_force(cmd.force_n);
    device.step(kDt);
  }
  r.rms_error_m = std::sqrt(sum_sq / ticks);
  return r;
}

TEST(PassiveTracking, LimpArmFollowsTheBeadWithinFiveMillimetresRms) {
  const TrackingResult r = track_there_and_back(PatientArmConfig{});
  std::cout << "[ passive tracking ] rms " << r.rms_error_m * 1e3 << " mm, max "
            << r.max_error_m * 1e3 << " mm, max coupling force " << r.max_coupling_force_n
            << " N\n";
  RecordProperty("rms_error_mm", std::to_string(r.rms_error_m * 1e3));
  EXPECT_LT(r.rms_error_m, 0.005);
  EXPECT_LT(r.max_coupling_force_n, 20.0);
  EXPECT_EQ(r.safety_flags, 0u);
}

TEST(PassiveTracking, WithoutWeightSupportTheHandSags) {
  PatientArmConfig arm;
  arm.weight_support = 0.0;
  const TrackingResult r = track_there_and_back(arm);
  std::cout << "[ passive tracking, no weight support ] rms " << r.rms_error_m * 1e3 << " mm\n";
  // The spring alone carries the arm: at K = 1000 N/m the hand sags about 11 mm RMS.
  EXPECT_GT(r.rms_error_m, 0.005);
}

}  // namespace
}  // namespace bead::engine
