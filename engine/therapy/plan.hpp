#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string_view>
#include <vector>

#include "engine/device/robot_config.hpp"
#include "engine/sim/ball.hpp"
#include "engine/sim/patient_model.hpp"
#include "engine/therapy/assist_as_needed.hpp"
#include "engine/trajectory/time_map.hpp"

namespace bead::engine {

enum class ExerciseKind : std::uint8_t {
  point_to_point,
  up_and_over,
  superposition,
  fork,
  intercept
};
enum class TherapyMode : std::uint8_t { passive, active_assisted, active };

std::string_view to_string(ExerciseKind kind);
std::string_view to_string(TherapyMode mode);
bool exercise_kind_from_string(std::string_view text, ExerciseKind& kind);
bool therapy_mode_from_string(std::string_view text, TherapyMode& mode);

// A later sub-movement of a superposition exercise (Amirabdollahian eqs 16-18, after Flash and
// Henis): a minimum-jerk displacement starting start_s after the first one.
struct SuperpositionPart {
  Eigen::Vector3d displacement = Eigen::Vector3d::Zero();
  double start_s = 0.0;
  double duration_s = 1.0;
};

// How the robot guides each movement of an exercise, with the defaults docs/api.md lists; every
// planned movement carries its exercise's (Movement).
struct MovementSettings {
  double rest_s = 0.5;  // before each movement
  double stiffness_n_per_m = 1000.0;
  double damping_ns_per_m = 40.0;
  double assistance = 1.0;
  double force_cap_n = kMaxTherapyForceCapN;
  // active_assisted (and forks in active mode): the patient initiates with a force above
  // force_threshold_n toward a target (eqs 19-22); after initiation_timeout_s the robot starts
  // the movement itself (active_assisted only).
  double force_threshold_n = 3.0;
  double initiation_timeout_s = 10.0;
  // active: no force while the hand is within corridor_m of the path; a stall is no progress
  // along the path for stall_s; a movement gives up after movement_timeout_s.
  double corridor_m = 0.02;
  double stall_s = 3.0;
  double movement_timeout_s = 120.0;
  // A movement has reached its target when the hand is this close to it.
  double target_radius_m = 0.02;
  // Assistance adapted between trials (active modes only).
  AssistAsNeeded adaptation;
};

// One exercise of a session plan, with the defaults docs/api.md lists. Plain configuration:
// the live state of a running exercise is in Session.
struct Exercise : MovementSettings {
  ExerciseKind kind = ExerciseKind::point_to_point;
  TherapyMode mode = TherapyMode::passive;
  // Where each movement starts ("from" of up_and_over).
  Eigen::Vector3d start = Eigen::Vector3d::Zero();
  // point_to_point: visited in order; up_and_over: its "to"; superposition: the first
  // sub-movement's target; fork: the offered targets (two or more); intercept: none.
  std::vector<Eigen::Vector3d> targets;
  bool return_to_start = false;
  double duration_s = 2.0;  // per movement; intercept: how long the ball is in play
  TimeMapSpec time_map;     // of each movement (Amirabdollahian section VI)
  int repetitions = 1;

  double height_m = 0.1;                 // up_and_over: the obstacle's height above the line
  std::vector<SuperpositionPart> parts;  // superposition: later sub-movements
  BallConfig launch;                     // intercept: the ball's launch position and velocity
};

// Whether an exercise's movement waits for the patient to initiate (and so takes a force
// threshold): every movement of active_assisted, and an active fork, whose path the choice makes.
inline bool waits_for_initiation(ExerciseKind kind, TherapyMode mode) {
  return mode == TherapyMode::active_assisted ||
         (mode == TherapyMode::active && kind == ExerciseKind::fork);
}

// A fork needs the patient to choose (the robot cannot move the arm passively to a choice it does
// not know); every other kind runs in every mode.
inline bool kind_takes_mode(ExerciseKind kind, TherapyMode mode) {
  return kind != ExerciseKind::fork || mode != TherapyMode::passive;
}

// The time map a mode runs on unless the exercise gives one: the active bead follows the
// patient's progress, the others run on the linear clock.
inline TimeMapSpec default_time_map(TherapyMode mode) {
  TimeMapSpec map;
  if (mode == TherapyMode::active) map.kind = TimeMapKind::progress;
  return map;
}

// The time maps a mode runs on: passive on the clock (linear or quadratic), an assisted movement
// is replanned on the linear clock, an active bead follows the patient's progress.
inline bool mode_allows_time_map(TherapyMode mode, TimeMapKind kind) {
  switch (mode) {
    case TherapyMode::passive:
      return kind != TimeMapKind::progress;
    case TherapyMode::active_assisted:
      return kind == TimeMapKind::linear;
    case TherapyMode::active:
      return kind == TimeMapKind::progress;
  }
  return false;
}

// The arm a plan was made for; a plan for the other arm runs mirrored (server/json/plan_frame.hpp).
enum class PlanArm : std::uint8_t { unspecified, left, right };

struct Plan {
  std::vector<Exercise> exercises;
  PlanArm arm = PlanArm::unspecified;
  // The session's own force cap: every exercise's force_cap_n is limited to it.
  double force_cap_n = kMaxTherapyForceCapN;
  // The session runs the plan's trials from this one on (0: all of them); a session that was
  // stopped part-way is continued with the rest.
  int start_at_trial = 0;
};

}  // namespace bead::engine
