#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string_view>

#include "engine/therapy/plan.hpp"
#include "engine/therapy/session_state.hpp"

namespace bead::engine {

// One control tick's telemetry, produced by the tick into a lock-free ring. Plain data: it is
// copied by value and packed into BLOBs by db/telemetry_codec (layout documented there).
struct Sample {
  double t_s = 0.0;                                             // session time
  Eigen::Vector3d hand_position = Eigen::Vector3d::Zero();      // end effector, m
  Eigen::Vector3d hand_velocity = Eigen::Vector3d::Zero();      // m/s
  Eigen::Vector3d interaction_force = Eigen::Vector3d::Zero();  // force sensor, N
  Eigen::Vector3d bead_position = Eigen::Vector3d::Zero();      // trajectory point, m
  Eigen::Vector3d command_force = Eigen::Vector3d::Zero();      // after safety limits, N
  std::int32_t trial_index = -1;  // -1 while resting between movements
  SessionState state = SessionState::running;
  std::uint8_t safety_flags = 0;  // engine/control/safety_limits.hpp SafetyFlag bits
  // The patient screen's input frame this tick applied (its seq); -1 when none did. Shown in
  // the live telemetry frames only, not stored.
  std::int64_t input_seq = -1;
};

// How a trial ended.
enum class TrialOutcome : std::uint8_t {
  reached,    // the hand came within the target radius
  timed_out,  // it did not, in the trial's time
  caught,     // intercept: the ball came within the catch radius of the hand
  missed,     // intercept: the ball's time in play ran out
  aborted,    // the session ended during the trial
};
std::string_view to_string(TrialOutcome outcome);
bool trial_outcome_from_string(std::string_view text, TrialOutcome& outcome);

// A finished movement (trial): what the tick measured while it ran.
struct TrialRecord {
  std::int32_t index = 0;
  std::int32_t exercise_index = 0;
  std::int32_t repetition = 0;
  bool is_return = false;  // the movement back to the start point
  Eigen::Vector3d from = Eigen::Vector3d::Zero();
  Eigen::Vector3d target = Eigen::Vector3d::Zero();
  double start_s = 0.0;
  double end_s = 0.0;
  double planned_duration_s = 0.0;
  double movement_time_s = 0.0;  // hand onset to offset (speed above 5% of its peak)
  double rms_hand_bead_m = 0.0;  // RMS distance between hand and bead over the movement
  double max_hand_bead_m = 0.0;
  double endpoint_error_m = 0.0;  // hand to target at the movement's end
  double peak_speed_m_per_s = 0.0;
  bool completed = true;  // false when the session ended during the movement
  ExerciseKind kind = ExerciseKind::point_to_point;
  TherapyMode mode = TherapyMode::passive;
  TrialOutcome outcome = TrialOutcome::reached;
  // Of the offered targets (one unless a fork): the one the movement went to, and the one the
  // simulated patient meant (-1: none selected / not known).
  std::int32_t selected_target = 0;
  std::int32_t intended_target = -1;
  bool robot_initiated = false;    // the patient did not initiate in time: the robot started
  double initiation_s = 0.0;       // from the cue to the movement's start (passive: 0)
  std::int32_t stalls = 0;         // active: stalls of progress along the path
  double assist_impulse_ns = 0.0;  // the integral of the robot's force magnitude over the trial
  // The assistance the trial ran with, and why it differs from the exercise's trial before.
  double assistance = 1.0;
  AssistanceChange assistance_change = AssistanceChange::none;
};

enum class SessionEventKind : std::uint8_t {
  state_changed,
  force_clamped,
  speed_limited,
  breakaway,
  telemetry_overflow,
  workspace_wall,      // value: how far into the soft wall's band (m)
  stall,               // active: no progress along the path for the exercise's stall_s (value)
  storage_fault,       // the session was stopped: telemetry could not be stored for value seconds
  input_connected,     // a patient screen's input socket opened (value: how many are open)
  input_ended,         // it closed (value: how many are open)
  assistance_changed,  // the therapist's change (value: the assistance; by_user: who)
  stiffness_changed,   // the therapist's change (value: the guidance stiffness, N/m; by_user: who)
};

// A state change or safety event, carried to the database and the dashboard.
struct SessionEvent {
  double t_s = 0.0;
  SessionEventKind kind = SessionEventKind::state_changed;
  SessionState state = SessionState::running;  // the new state for state_changed
  double value = 0.0;                          // e.g. requested force for force_clamped
  std::int64_t by_user = 0;                    // who asked for it (0: nobody, or not known)
};

std::string_view to_string(SessionEventKind kind);
std::optional<SessionEventKind> session_event_kind_from_string(std::string_view text);

}  // namespace bead::engine
