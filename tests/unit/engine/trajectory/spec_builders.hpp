#pragma once

// Building blocks for trajectory specs in the tests.

#include <Eigen/Core>

#include "engine/trajectory/trajectory_spec.hpp"

namespace bead::engine::spec_builders {

inline TrajectorySpec movement(TrajectoryKind kind, const Eigen::Vector3d& from,
                               const Eigen::Vector3d& to, double duration_s, double start_s = 0.0) {
  TrajectorySpec s;
  s.kind = kind;
  s.from.p = from;
  s.to.p = to;
  s.duration_s = duration_s;
  s.start_s = start_s;
  return s;
}

}  // namespace bead::engine::spec_builders
