#pragma once

#include "engine/therapy/movement_schedule.hpp"
#include "engine/therapy/plan.hpp"

namespace bead::engine {

// A plan that passed check_plan with its movements, expanded once: what a session runs, its
// movement list and its paths are read from this.
struct LoadedPlan {
  Plan plan;
  MovementSchedule schedule;
};

}  // namespace bead::engine
