#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "engine/therapy/plan.hpp"

namespace bead::testing {

inline engine::PatientModel patient(double strength, std::uint64_t seed) {
  engine::PatientModel p;
  p.strength = strength;
  p.seed = seed;
  return p;
}

inline engine::Exercise fork_exercise(engine::TherapyMode mode, int repetitions) {
  engine::Exercise e;
  e.kind = engine::ExerciseKind::fork;
  e.mode = mode;
  e.targets = {Eigen::Vector3d(0.1, 0.1, 0), Eigen::Vector3d(0.12, -0.06, 0),
               Eigen::Vector3d(-0.08, 0.06, 0.05)};
  e.return_to_start = true;
  e.repetitions = repetitions;
  e.duration_s = 1.0;
  e.rest_s = 0.2;
  e.initiation_timeout_s = 3.0;
  return e;
}

inline engine::Exercise intercept_exercise(engine::TherapyMode mode) {
  engine::Exercise e;
  e.kind = engine::ExerciseKind::intercept;
  e.mode = mode;
  // Tossed up from below the workspace, it peaks inside it about 0.47 s after the launch.
  e.launch.position = Eigen::Vector3d(0.05, 0.35, -1.0);
  e.launch.velocity = Eigen::Vector3d(0.0, -0.5, 4.65);
  e.duration_s = 1.5;
  e.corridor_m = 0.1;
  return e;
}

// Every kind and mode in one plan, with a patient that trembles, tires and chooses at random.
inline engine::Plan mixed_plan() {
  using engine::Exercise;
  using engine::TherapyMode;
  using engine::TimeMapKind;
  Exercise reach;
  reach.targets = {Eigen::Vector3d(0.1, 0.05, 0.0)};
  reach.return_to_start = true;
  reach.duration_s = 1.0;
  Exercise over;
  over.kind = engine::ExerciseKind::up_and_over;
  over.targets = {Eigen::Vector3d(0.0, 0.12, 0.0)};
  over.height_m = 0.08;
  over.mode = TherapyMode::active_assisted;
  Exercise fork = fork_exercise(TherapyMode::active_assisted, 2);
  Exercise active_fork = fork_exercise(TherapyMode::active, 1);
  active_fork.time_map.kind = TimeMapKind::progress;
  Exercise shelf;
  shelf.kind = engine::ExerciseKind::superposition;
  shelf.mode = TherapyMode::active;
  shelf.time_map.kind = TimeMapKind::progress;
  shelf.targets = {Eigen::Vector3d(0.1, 0.0, 0.0)};
  shelf.parts = {engine::SuperpositionPart{Eigen::Vector3d(0, 0, 0.08), 0.7, 1.2}};
  shelf.return_to_start = true;
  Exercise ball = intercept_exercise(TherapyMode::active_assisted);
  return engine::Plan{{reach, over, fork, active_fork, shelf, ball}};
}

inline engine::PatientModel trembling_patient() {
  engine::PatientModel p = patient(0.6, 42);
  p.intent.random = true;
  p.tremor.amplitude_n = 1.5;
  p.tremor.frequency_hz = 5.0;
  p.tone_ns_per_m = 5.0;
  p.fatigue_per_min = 0.1;
  p.weight_support = 0.8;
  return p;
}

}  // namespace bead::testing
