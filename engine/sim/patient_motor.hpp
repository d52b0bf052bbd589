#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "engine/sim/ball.hpp"
#include "engine/sim/patient_model.hpp"
#include "engine/trajectory/quintic.hpp"
#include "engine/trajectory/trajectory.hpp"

namespace bead::engine {

// A movement the patient is asked to make: a cue at start_s (session time) toward target.
struct PatientCue {
  std::int32_t id = -1;  // the movement; -1: nothing asked
  double start_s = 0.0;
  Eigen::Vector3d target = Eigen::Vector3d::Zero();
  double duration_s = 1.0;  // the pace the patient plans its own movement at
  // A shaped movement (over an obstacle, to a shelf): the patient follows this path, seen as
  // the therapist showed it, rather than planning a straight reach. Not owned.
  const Trajectory* path = nullptr;
  // An intercept: the ball (launched at ball_launch_s, session time) is the target instead.
  bool has_ball = false;
  BallConfig ball;
  double ball_launch_s = 0.0;
};

// The simulated patient's motor behaviour (docs/architecture.md "Simulation"): after its reaction
// time it plans its own minimum-jerk movement from where its hand is (a general quintic, Fligge
// eq 6, when the hand is already moving) to the target it intends, and follows it with a push
// bounded by its strength, which fatigue wears down; tone resists velocity; tremor adds a
// sinusoidal force along a seeded direction. For a ball it follows Fligge's catching strategy: a
// predictive sub-movement toward near the interception point that ends at rest (the point of
// minimal velocity), then a corrective sub-movement onto the ball's predicted position at the
// interception time. Deterministic for a seed; allocates nothing.
class PatientMotor {
 public:
  explicit PatientMotor(const PatientModel& model);

  // The force the patient's arm applies at the wrist over the next period.
  Eigen::Vector3d force(double t_s, double dt_s, const Eigen::Vector3d& hand_position,
                        const Eigen::Vector3d& hand_velocity, const PatientCue& cue);
  // Of `options` offered targets, the index the patient goes for (its intent); -1 for a
  // person, whose intent is not known.
  std::int32_t choose(std::int32_t options);
  // A person's push at the screen (the input, zero when there is none or it is stale), for the
  // next force() of a human patient: scaled by strength and capped at input_cap_n.
  void set_human_push(const Eigen::Vector3d& force_n) { human_push_ = force_n; }
  bool human() const { return model_.kind == PatientKind::human; }
  // While the session is paused the patient stops and relaxes its push over kRelaxS (as a
  // patient told to wait would); after it, it plans its movement again from where the hand is.
  void set_paused(bool paused) { paused_ = paused; }
  static constexpr double kRelaxS = 0.2;

  // strength after fatigue, 0..1
  double effective_strength() const;
  double pushing_s() const { return pushing_s_; }
  const Eigen::Vector3d& tremor_direction() const { return tremor_direction_; }

 private:
  double uniform();  // [0, 1), from the seed
  // Plans the next sub-movement for the cue at t_s from the hand's state.
  void plan(double t_s, const Eigen::Vector3d& hand_position, const Eigen::Vector3d& hand_velocity,
            const PatientCue& cue);

  PatientModel model_;
  std::uint64_t random_state_;
  Eigen::Vector3d tremor_direction_ = Eigen::Vector3d::UnitZ();
  double tremor_phase_ = 0.0;
  std::int32_t cue_id_ = -1;
  bool planned_ = false;
  int sub_movement_ = 0;  // of a catch: 1 predictive, 2 corrective
  double intercept_s_ = 0.0;
  double plan_start_s_ = 0.0;
  Quintic plan_;
  const Trajectory* shaped_ = nullptr;  // followed instead of plan_ when set
  double pushing_s_ = 0.0;
  std::uint32_t choices_ = 0;
  bool paused_ = false;
  bool was_paused_ = false;
  double paused_local_s_ = 0.0;  // where along its plan the patient stopped
  double effort_ = 1.0;          // 0 relaxed .. 1 pushing as planned
  Eigen::Vector3d human_push_ = Eigen::Vector3d::Zero();
};

}  // namespace bead::engine
