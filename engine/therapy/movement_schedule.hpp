#pragma once

#include <cstdint>
#include <vector>

#include "engine/therapy/plan.hpp"
#include "engine/trajectory/trajectory.hpp"

namespace bead::engine {

// One planned movement of the bead: a trial. Times are plan time (which stands still while
// the session is paused).
struct Movement {
  std::int32_t index = 0;
  std::int32_t exercise_index = 0;
  std::int32_t repetition = 0;
  bool is_return = false;
  double start_s = 0.0;  // the bead starts moving
  double end_s = 0.0;    // the trial's window closes (the next movement's rest begins)
  Trajectory path;
  double stiffness_n_per_m = 1000.0;
  double damping_ns_per_m = 40.0;
  double assistance = 1.0;
  double force_cap_n = 100.0;
};

// A plan expanded into its movements, in order. Each repetition of an exercise runs
// start -> target_1 [-> start] -> target_2 [-> start] ...; each movement is preceded by the
// exercise's rest. The session completes after the last movement's window.
struct MovementSchedule {
  std::vector<Movement> movements;
  double duration_s = 0.0;
  Eigen::Vector3d home = Eigen::Vector3d::Zero();  // where the hand starts

  static MovementSchedule from_plan(const Plan& plan);
  // The movement whose window contains plan time t, or -1 before the first one.
  std::int32_t movement_at(double t_s, std::int32_t hint) const;
};

}  // namespace bead::engine
