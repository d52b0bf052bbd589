#pragma once

#include <memory>

#include "engine/device/haptic_device.hpp"
#include "engine/device/robot_config.hpp"
#include "engine/device/simulated_patient_arm.hpp"
#include "engine/sim/patient_arm_config.hpp"

namespace bead::engine {

// Where the simulated patient's joints are, in the robot base frame (for display and tests).
struct ArmPose {
  Eigen::Vector3d shoulder = Eigen::Vector3d::Zero();
  Eigen::Vector3d elbow = Eigen::Vector3d::Zero();
  Eigen::Vector3d wrist = Eigen::Vector3d::Zero();
};

// HapticMaster-class admittance robot and a limp patient arm, simulated together in one ODE
// world (docs/architecture.md "Simulation": implicit admittance, joint feedback as the sensor).
// Every thread that constructs or steps it calls ode_thread_init() once first (ODE's per-thread
// data); it may be stepped by one thread at a time, not always the same one (a covering worker:
// engine/therapy/worker_group.hpp). Each world has its own threading implementation.
class SimulatedHapticMaster final : public HapticDevice, public SimulatedPatientArm {
 public:
  SimulatedHapticMaster(const RobotConfig& robot, const PatientArmConfig& arm,
                        const Eigen::Vector3d& start_position_m);
  ~SimulatedHapticMaster() override;
  SimulatedHapticMaster(const SimulatedHapticMaster&) = delete;
  SimulatedHapticMaster& operator=(const SimulatedHapticMaster&) = delete;

  DeviceState read() const override;
  void command_force(const Eigen::Vector3d& force_n) override;
  void step(double dt_s) override;
  void set_enabled(bool enabled) override;

  // Force on the wrist the patient's own muscles produce (engine/sim/patient_motor; zero for a
  // limp arm).
  void set_patient_force(const Eigen::Vector3d& force_n) override;
  bool broke_away() const override;  // the orthosis released during the last step

  Eigen::Vector3d hand_position() const;  // patient's wrist, for tracking metrics
  // The arm's joint positions; all zero when no patient is attached.
  ArmPose arm_pose() const;
  // The benchmarks' baseline: one bare dWorldStep of the same bodies and joints (with only the
  // arm's weight support applied), none of step()'s command, patient force, joint damping,
  // sensing or breakaway check. Not for control.
  void world_step_only(double dt_s);

 private:
  struct World;
  std::unique_ptr<World> world_;
};

// ODE global init (dInitODE2) once per process and dAllocateODEDataForThread once per thread;
// safe to call repeatedly.
void ode_thread_init();

}  // namespace bead::engine
