#pragma once

#include "engine/therapy/plan.hpp"

namespace bead::testing {

// The demo plan: two passive point-to-point reaches with return, twice, 1.5 s each.
inline engine::Plan demo_plan() {
  engine::Exercise e;
  e.targets = {Eigen::Vector3d(0.12, 0, 0), Eigen::Vector3d(0, 0.1, 0.05)};
  e.return_to_start = true;
  e.duration_s = 1.5;
  e.repetitions = 2;
  e.rest_s = 0.5;
  return engine::Plan{{e}};
}

}  // namespace bead::testing
