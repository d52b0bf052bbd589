#pragma once

#include <Eigen/Core>

namespace bead::engine {

// Simulated patient's arm (docs/api.md "Device", its arm): upper arm and forearm+hand, shoulder
// ball joint fixed to the torso, elbow hinge, wrist coupled to the end effector (orthosis).
struct PatientArmConfig {
  double upper_arm_mass_kg = 2.0;
  double upper_arm_length_m = 0.30;
  double forearm_mass_kg = 1.6;
  double forearm_length_m = 0.33;
  // Shoulder position in the robot base frame (patient sits at -x, facing +x; right arm).
  Eigen::Vector3d shoulder_position_m = Eigen::Vector3d(-0.35, 0.15, 0.20);
  // Passive viscosity of the limp shoulder and elbow (relative angular velocity). It damps the
  // arm's free swivel about the shoulder-wrist line; 0 disables it.
  double joint_damping_nms_per_rad = 0.2;
  double weight_support = 1.0;      // fraction of the arm's weight compensated (0..1)
  double breakaway_force_n = 60.0;  // orthosis releases above this coupling force
  bool attached = true;             // false: robot runs without a patient
};

}  // namespace bead::engine
