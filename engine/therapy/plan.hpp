#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "engine/sim/patient_model.hpp"
#include "engine/trajectory/time_map.hpp"

namespace bead::engine {

enum class ExerciseKind : std::uint8_t { point_to_point };
enum class TherapyMode : std::uint8_t { passive };

// One exercise of a session plan, with the defaults docs/api.md lists. Plain configuration:
// the live state of a running exercise is in Session.
struct Exercise {
  ExerciseKind kind = ExerciseKind::point_to_point;
  TherapyMode mode = TherapyMode::passive;
  Eigen::Vector3d start = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3d> targets;
  bool return_to_start = false;
  double duration_s = 2.0;  // per movement
  TimeMapSpec time_map;     // of each movement (Amirabdollahian section VI)
  int repetitions = 1;
  double rest_s = 0.5;  // before each movement
  double stiffness_n_per_m = 1000.0;
  double damping_ns_per_m = 40.0;
  double assistance = 1.0;
  double force_cap_n = 100.0;
};

struct Plan {
  std::vector<Exercise> exercises;
};

}  // namespace bead::engine
