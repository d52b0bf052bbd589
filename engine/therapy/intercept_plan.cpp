#include "engine/therapy/intercept_plan.hpp"

#include <cmath>

#include "engine/device/workspace.hpp"

namespace bead::engine {

Eigen::Vector3d ball_position_at(const BallConfig& ball, double t_s) {
  return ball.position + ball.velocity * t_s + 0.5 * t_s * t_s * ball.gravity;
}

std::optional<InterceptPlan> plan_intercept(const RobotConfig& robot, const Eigen::Vector3d& start,
                                            const BallConfig& ball, const InterceptSearch& search) {
  std::optional<InterceptPlan> best;
  double best_distance = 0.0;
  const auto steps = static_cast<long>(std::floor(search.window_s / search.step_s));
  for (long k = static_cast<long>(std::ceil(search.min_lead_s / search.step_s)); k <= steps; ++k) {
    const double t = static_cast<double>(k) * search.step_s;
    const Eigen::Vector3d p = ball_position_at(ball, t);
    if (!workspace_violation(robot, p, search.margin_m).empty()) continue;
    const double d = (p - start).norm();
    if (!best || d < best_distance) {
      best = InterceptPlan{t, p};
      best_distance = d;
    }
  }
  return best;
}

}  // namespace bead::engine
