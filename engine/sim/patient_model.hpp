#pragma once

#include <cstdint>
#include <vector>

namespace bead::engine {

struct TremorConfig {
  double amplitude_n = 0.0;  // peak of the tremor force at the wrist
  double frequency_hz = 6.0;
};

// Which of several offered targets the patient goes for (forks): the scripted indices in
// order, one per choice (the last repeats), or a seeded random pick.
struct IntentConfig {
  bool random = false;
  std::vector<std::int32_t> targets;
};

// Who moves the patient's arm: the simulated patient's own motor model, or a person at a
// patient screen whose input is the patient's push (scaled by strength, with tone and tremor
// added, so that a healthy person can feel a simulated impairment).
enum class PatientKind : std::uint8_t { simulated, human };

inline constexpr double kUnlimitedReachM = 1.0;  // farther than the robot reaches

// The simulated patient (docs/api.md "Patient model"); plain configuration with defaults.
// The same model and seed give the same forces, tick for tick.
struct PatientModel {
  PatientKind kind = PatientKind::simulated;
  double input_cap_n = 40.0;  // human: the largest push a screen's input gives
  double strength = 0.0;      // 0 limp .. 1 healthy: bounds the patient's own push
  std::uint64_t seed = 0;
  double weight_support = 1.0;   // fraction of the arm's weight compensated
  double tone_ns_per_m = 0.0;    // velocity-dependent resistance (spasticity)
  TremorConfig tremor;           // amplitude 0: none
  double reaction_time_s = 0.3;  // from a movement's cue to the patient's own start
  double fatigue_per_min = 0.0;  // fraction of strength lost per minute of pushing
  // The farthest from the workspace centre the patient's own movements take the hand (a short
  // reach after a stroke); a target beyond it is aimed at only as far as this.
  double reach_m = kUnlimitedReachM;
  IntentConfig intent;
  // Of the motor model itself (not in the JSON): the push of a healthy arm at the wrist, and the
  // gains with which the patient follows its own planned movement.
  double max_force_n = 40.0;
  double tracking_stiffness_n_per_m = 400.0;
  double tracking_damping_ns_per_m = 40.0;
};

}  // namespace bead::engine
