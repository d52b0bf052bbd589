#include "engine/device/replay_device.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace bead::engine {
namespace {

constexpr double kDt = 0.001;

DeviceState at(double x, double vx, double fx) {
  DeviceState s;
  s.position = Eigen::Vector3d(x, 0.0, 0.0);
  s.velocity = Eigen::Vector3d(vx, 0.0, 0.0);
  s.interaction_force = Eigen::Vector3d(fx, 0.0, 0.0);
  return s;
}

TEST(ReplayDevice, StartsAtTheStartDisabledThenPlaysOneRecordedStatePerStep) {
  ReplayDevice device(at(0.0, 0.0, 0.0), {at(0.1, 1.0, 2.0), at(0.2, 3.0, 4.0)});
  EXPECT_EQ(device.read().position.x(), 0.0);
  EXPECT_FALSE(device.read().enabled);
  device.step(kDt);
  EXPECT_EQ(device.read().position.x(), 0.1);
  EXPECT_EQ(device.read().velocity.x(), 1.0);
  EXPECT_EQ(device.read().interaction_force.x(), 2.0);
  device.step(kDt);
  EXPECT_EQ(device.read().position.x(), 0.2);
  EXPECT_EQ(device.steps_played(), 2u);
}

TEST(ReplayDevice, StaysAtTheLastStateAfterTheRecording) {
  ReplayDevice device(at(0.0, 0.0, 0.0), {at(0.1, 1.0, 2.0)});
  for (int i = 0; i < 5; ++i) device.step(kDt);
  EXPECT_EQ(device.read().position.x(), 0.1);
  EXPECT_EQ(device.steps_played(), 1u);
}

TEST(ReplayDevice, FollowsTheRecordingWhateverIsCommanded) {
  ReplayDevice device(at(0.0, 0.0, 0.0), {at(0.1, 1.0, 2.0)});
  device.set_enabled(true);
  device.command_force(Eigen::Vector3d(-100.0, 50.0, 0.0));
  device.step(kDt);
  EXPECT_EQ(device.read().position, Eigen::Vector3d(0.1, 0.0, 0.0));
}

TEST(ReplayDevice, ReportsTheEnabledStateItWasSetToAcrossSteps) {
  ReplayDevice device(at(0.0, 0.0, 0.0), {at(0.1, 1.0, 2.0), at(0.2, 3.0, 4.0)});
  device.set_enabled(true);
  device.step(kDt);
  EXPECT_TRUE(device.read().enabled);
  device.set_enabled(false);
  device.step(kDt);
  EXPECT_FALSE(device.read().enabled);
}

TEST(ReplayDevice, AStepOfNoTimeMovesNothing) {
  ReplayDevice device(at(0.0, 0.0, 0.0), {at(0.1, 1.0, 2.0)});
  device.step(0.0);
  device.step(std::nan(""));
  EXPECT_EQ(device.read().position.x(), 0.0);
  EXPECT_EQ(device.steps_played(), 0u);
}

}  // namespace
}  // namespace bead::engine
