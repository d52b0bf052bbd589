#include "engine/therapy/fork_selection.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace bead::engine {

ForkSelection select_fork_target(const Eigen::Vector3d& start, const Eigen::Vector3d* targets,
                                 std::size_t count, const Eigen::Vector3d& force_n,
                                 double threshold_n) {
  ForkSelection out;
  if (targets == nullptr || count == 0 || !force_n.allFinite() || !start.allFinite()) return out;
  const double force = force_n.norm();
  // A zero force has no direction, whatever the threshold.
  if (!(force > 0.0) || !(force >= threshold_n)) return out;

  std::int32_t best = -1;
  double best_cosine = -std::numeric_limits<double>::infinity();
  double best_projection = 0.0;
  for (std::size_t i = 0; i < count; ++i) {
    const Eigen::Vector3d v = targets[i] - start;  // eqs 19-20
    const double length = v.norm();
    if (!(length > 0.0) || !std::isfinite(length)) continue;
    const double projection = force_n.dot(v) / length;                // F.V/|V| = |F| cos(theta)
    const double cosine = std::clamp(projection / force, -1.0, 1.0);  // eqs 21-22
    if (cosine > best_cosine) {  // strict: ties keep the lowest index
      best = static_cast<std::int32_t>(i);
      best_cosine = cosine;
      best_projection = projection;
    }
  }
  if (best < 0 || !(best_cosine >= 0.0)) return out;
  // One target: there is nothing to choose between, so the force must push toward it.
  if (count == 1 && !(best_projection >= threshold_n)) return out;
  out.target = best;
  out.cosine = best_cosine;
  return out;
}

}  // namespace bead::engine
