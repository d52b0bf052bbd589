#pragma once

#include <Eigen/Core>
#include <optional>

#include "engine/device/robot_config.hpp"
#include "engine/sim/ball.hpp"

namespace bead::engine {

// Where and when the robot's plan meets a launched ball: of the ball's positions inside the
// workspace (shrunk by margin_m) from min_lead_s to window_s after the launch, the one nearest
// the hand's start. Nothing when the ball never enters the workspace in that time.
struct InterceptPlan {
  double t_s = 0.0;  // after the launch
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
};

struct InterceptSearch {
  double window_s = 2.0;
  double min_lead_s = 0.3;  // no one catches a ball sooner than this after its launch
  double margin_m = 0.01;
  double step_s = 0.001;
};

std::optional<InterceptPlan> plan_intercept(const RobotConfig& robot, const Eigen::Vector3d& start,
                                            const BallConfig& ball, const InterceptSearch& search);

Eigen::Vector3d ball_position_at(const BallConfig& ball, double t_s);

}  // namespace bead::engine
