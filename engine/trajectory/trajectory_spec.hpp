#pragma once

#include <string_view>
#include <vector>

#include "engine/trajectory/quintic.hpp"
#include "engine/trajectory/tau_polynomials.hpp"
#include "engine/trajectory/time_map.hpp"

namespace bead::engine {

enum class TrajectoryKind { min_jerk, quintic, tau7, up_and_over, superposition };

// What a trajectory is, as a plan or a researcher writes it (the JSON "spec" of docs/api.md).
// Plain data with defaults; Trajectory::build checks it and compiles it for evaluation.
struct TrajectorySpec {
  TrajectoryKind kind = TrajectoryKind::min_jerk;
  // min_jerk, tau7 and up_and_over use only the positions; quintic all three states.
  BoundaryState from;
  BoundaryState to;
  double duration_s = 1.0;
  double mid_velocity_ratio = OddTau7::kMinimumJerkRatio;  // tau7, up_and_over: b / Delta
  double height_m = 0.0;                                   // up_and_over: lift H at tau = 0
  TimeMapSpec time_map;
  double start_s = 0.0;                    // as a superposition component
  std::vector<TrajectorySpec> components;  // superposition
};

const char* to_string(TrajectoryKind kind);
bool trajectory_kind_from_string(std::string_view text, TrajectoryKind& kind);

// Limits of a spec, shared by the checks and their documentation.
struct TrajectoryLimits {
  static constexpr double kMinDurationS = 1e-3;
  static constexpr double kMaxDurationS = 3600.0;
  static constexpr double kMaxCoordinateM = 100.0;
  static constexpr double kMaxSpeedMPerS = 100.0;
  static constexpr double kMaxAccelerationMPerS2 = 1e4;
  static constexpr double kMaxHeightM = 10.0;
  static constexpr std::size_t kMaxComponents = 32;  // in one superposition, nested ones included
  static constexpr int kMaxNesting = 4;
};

}  // namespace bead::engine
