#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <vector>

#include "engine/device/device_state.hpp"
#include "engine/device/robot_config.hpp"
#include "engine/sim/ball.hpp"
#include "engine/sim/patient_motor.hpp"
#include "engine/therapy/movement_schedule.hpp"
#include "engine/therapy/sample.hpp"
#include "engine/therapy/trial_tracker.hpp"
#include "engine/trajectory/quintic.hpp"

namespace bead::engine {

// What the therapy controller asks of the robot in one tick.
struct Guidance {
  std::int32_t trial_index = -1;  // -1 between trials (resting)
  TrajectoryPoint bead;
  Eigen::Vector3d force_n = Eigen::Vector3d::Zero();  // before the soft wall and the limits
  double force_cap_n = kMaxTherapyForceCapN;
  bool new_cue = false;         // a trial began: cue() asks the patient for its movement
  double stall_s = 0.0;         // > 0: a stall of this length was detected in this tick
  bool trial_finished = false;  // finished_trial() holds it
};

// Runs a schedule's movements in order in their therapy modes (docs/architecture.md "Therapy",
// Amirabdollahian section VII): each is a rest, then in the active modes a wait for the patient
// to initiate, the movement, and (with the robot guiding) a settling at the target. Measures
// each trial. Runs on the tick: allocates nothing after reserve().
class TrialRunner {
 public:
  explicit TrialRunner(const MovementSchedule& schedule);  // kept by reference
  explicit TrialRunner(MovementSchedule&&) = delete;

  void reserve(double dt_s);
  // One tick. plan_dt_s is the plan clock's advance (0 while paused); clock_rate scales the
  // bead's derivatives; holding: the session is paused and the hand is held where it is.
  Guidance step(double now_s, double plan_dt_s, double clock_rate, bool holding,
                const DeviceState& hand);
  // This tick's telemetry, for the running trial's measurement.
  void record(const Sample& sample);
  // The session ended: the running trial (if any) ends as aborted, or as reached when its
  // movement had finished, at its last recorded sample. True when there was one
  // (finished_trial() holds it).
  bool abort();

  // The therapist's change of assistance: the current movement's exercise runs with
  // `assistance` (within its rule's bounds, if it has one) from now on, ramped in over
  // kAssistanceRampS. The assistance it applied; nullopt once every movement has run.
  std::optional<double> set_assistance(double assistance);
  static constexpr double kAssistanceRampS = 0.5;
  // The therapist's change of guidance stiffness: the current movement's exercise guides with
  // `scale` (kMinStiffnessScale..1) of its planned stiffness from now on, ramped in over
  // kAssistanceRampS, so the guidance never gets stiffer than the plan that was checked. The
  // stiffness it applied (N/m); nullopt once every movement has run.
  std::optional<double> set_stiffness_scale(double scale);
  static constexpr double kMinStiffnessScale = 0.1;

  // The patient's intent for the trial that began this tick (forks: an offered target's index).
  void set_intended(std::int32_t target);
  const PatientCue& cue() const { return cue_; }
  const TrialRecord& finished_trial() const { return finished_; }
  bool done() const { return index_ >= static_cast<std::int32_t>(schedule_.movements.size()); }
  std::int32_t current_index() const { return index_; }
  const Ball& ball() const { return ball_; }

 private:
  enum class Phase : std::uint8_t { rest, waiting, moving, settling };

  // The movement's live path: the planned trajectory (its start moved to where the bead is, the
  // offset fading out over the movement), or a quintic planned in the tick.
  struct LivePath {
    const Trajectory* planned = nullptr;
    Eigen::Vector3d offset = Eigen::Vector3d::Zero();
    Quintic quintic;
    TrajectoryPoint at(double t_s) const;
    double duration_s() const;
    Eigen::Vector3d end() const { return at(duration_s()).position; }
  };

  const Movement& movement() const { return schedule_.movements[static_cast<std::size_t>(index_)]; }
  void begin_trial(double now_s, const DeviceState& hand, Guidance& g);
  void start_moving(const DeviceState& hand, std::int32_t target, bool robot_initiated);
  void finish_trial(TrialOutcome outcome, const Eigen::Vector3d& hold, Guidance& g);
  // The force-detected initiation of the waiting phase (eqs 19-22); -1 while none.
  std::int32_t detect_initiation(const DeviceState& hand, double plan_dt_s);
  // One tick's parts: the phase's transitions, the robot's guidance, the trial's outcome.
  void advance(double now_s, double plan_dt_s, const DeviceState& hand, Guidance& g);
  void guide(const DeviceState& hand, double clock_rate, bool holding, Guidance& g);
  void decide(const DeviceState& hand, Guidance& g);
  void guide_moving(const DeviceState& hand, double clock_rate, Guidance& g);
  void follow_progress(const DeviceState& hand, Guidance& g);
  // The assistance a movement runs with: its exercise's, or the rule's for its exercise.
  double assistance_of(const Movement& m) const;
  double stiffness_of(const Movement& m) const;  // N/m, the live share of the planned
  bool adapts(const Movement& m) const;

  const MovementSchedule& schedule_;
  // Per exercise: the assist-as-needed state, and the assistance of its last reach (its
  // returns run with that one). Sized by reserve().
  std::vector<AssistanceState> assistance_;
  std::vector<double> reach_assistance_;
  std::vector<double>
      live_assistance_;  // the therapist's, of an exercise without a rule (NaN: none)
  // The ramp from the assistance before the therapist's change to the one after.
  std::int32_t ramp_exercise_ = -1;
  double ramp_from_ = 1.0;
  double ramp_t_s_ = 0.0;
  // Per exercise, the share of its planned stiffness it guides with (1 until changed), and the
  // ramp from the share before the therapist's change to the one after.
  std::vector<double> stiffness_scale_;
  std::int32_t stiffness_ramp_exercise_ = -1;
  double stiffness_ramp_from_ = 1.0;
  double stiffness_ramp_t_s_ = 0.0;
  TrialTracker tracker_;
  TrialRecord finished_;
  PatientCue cue_;
  Ball ball_{BallConfig{}};

  std::int32_t index_ = 0;
  Phase phase_ = Phase::rest;
  double phase_t_s_ = 0.0;  // plan time in the phase
  double trial_t_s_ = 0.0;  // plan time since the trial began
  Eigen::Vector3d hold_;    // where the bead rests between movements
  Eigen::Vector3d origin_;  // where the running movement starts
  LivePath path_;
  std::int32_t selected_ = 0;
  bool tracking_ = false;
  bool was_holding_ = false;
  Eigen::Vector3d pause_hold_ = Eigen::Vector3d::Zero();

  // Initiation: the force sensor's bias over the first kTareS of the wait, then a sustained
  // selection of the same target.
  Eigen::Vector3d tare_sum_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d tare_ = Eigen::Vector3d::Zero();
  double tare_t_s_ = 0.0;
  std::int32_t candidate_ = -1;
  double candidate_t_s_ = 0.0;

  // Active: progress along the path (its nominal time) and stalls.
  double progress_s_ = 0.0;
  double last_progress_s_ = 0.0;
  double last_progress_at_s_ = 0.0;
  bool stalled_ = false;
};

}  // namespace bead::engine
