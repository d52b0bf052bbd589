#pragma once

#include <cstddef>
#include <vector>

#include "engine/device/haptic_device.hpp"

namespace bead::engine {

// A recorded device played back: each step moves on to the next recorded state (what the
// device reported after that step), whatever is commanded; after the last one it stays there.
// One recorded state per step, so it is stepped at the recording's control rate. The control
// loop runs on it as on a robot, e.g. on a recorded session's telemetry
// (engine/therapy/sample_replay.hpp).
class ReplayDevice final : public HapticDevice {
 public:
  // `start`: the state before the first recorded step.
  ReplayDevice(const DeviceState& start, std::vector<DeviceState> recording);

  DeviceState read() const override;
  // The recording does not follow commands.
  void command_force(const Eigen::Vector3d&) override {}
  void step(double dt_s) override;
  void set_enabled(bool enabled) override;

  std::size_t steps_played() const { return next_; }

 private:
  std::vector<DeviceState> recording_;
  std::size_t next_ = 0;
  DeviceState current_;
};

}  // namespace bead::engine
