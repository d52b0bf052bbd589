#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>

namespace bead::engine {

// Which target of a fork junction the patient's force chooses (Amirabdollahian section V).
struct ForkSelection {
  std::int32_t target = -1;  // index into the targets; -1: none selected
  double cosine = 0.0;       // cos(theta) of the selected target; 0 when none is selected
};

// The Fork algorithm (Amirabdollahian eqs 19-22) for `count` targets: V_i = targets[i] - start,
// cos(theta_i) = F.V_i / (|F| |V_i|). With |F| >= threshold_n and the largest cos(theta_i) >= 0,
// selects the target with the largest (ties: the lowest index). A single target is selected
// when the force's component toward it, F.V/|V|, is at least threshold_n (and not negative).
// Targets at the start, a non-finite or zero force, and no targets select nothing.
ForkSelection select_fork_target(const Eigen::Vector3d& start, const Eigen::Vector3d* targets,
                                 std::size_t count, const Eigen::Vector3d& force_n,
                                 double threshold_n);

}  // namespace bead::engine
