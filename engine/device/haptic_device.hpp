#pragma once

#include <Eigen/Core>

#include "engine/device/device_state.hpp"

namespace bead::engine {

// The seam between the control loop and a robot. The simulated HapticMaster
// (engine/sim/simulated_haptic_master) and the replay of a recording (replay_device) implement
// it; a hardware adapter (the HapticMaster's string protocol over IP) can implement it later.
// What only a simulation has, the simulated patient's arm, is apart (SimulatedPatientArm).
// Every method is called from the control tick: none may block, allocate or do I/O.
class HapticDevice {
 public:
  virtual ~HapticDevice() = default;

  virtual DeviceState read() const = 0;
  // The controller's force on the end effector for the next step, already safety-clamped.
  virtual void command_force(const Eigen::Vector3d& force_n) = 0;
  // Advance by one control period. A hardware device waits for nothing here (it is paced by
  // the runner); the simulation integrates its world.
  virtual void step(double dt_s) = 0;
  // Disabled: the device commands no force (the robot's safe state after an e-stop).
  virtual void set_enabled(bool enabled) = 0;
};

}  // namespace bead::engine
