#pragma once

#include <Eigen/Core>

namespace bead::engine {

// What a simulated device has beyond a robot: the simulated patient's arm in the orthosis. The
// session moves it with the simulated patient's own muscles (engine/sim/patient_motor) and ends
// when the orthosis breaks away. A real robot's patient moves their own arm, and a replayed
// session's motion is in its recording, so such devices have none. Called from the control
// tick: neither method may block, allocate or do I/O.
class SimulatedPatientArm {
 public:
  // Force on the wrist from the patient's muscles over the next step.
  virtual void set_patient_force(const Eigen::Vector3d& force_n) = 0;
  // The orthosis released during the last step.
  virtual bool broke_away() const = 0;

 protected:
  ~SimulatedPatientArm() = default;
};

}  // namespace bead::engine
