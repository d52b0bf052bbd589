#pragma once

#include <Eigen/Core>

namespace bead::engine {

// A ball thrown in the simulated room for intercept exercises (after Fligge): launched at
// `position` with `velocity`, flying under gravity (no drag), caught when it comes within
// catch_radius_m of the hand.
struct BallConfig {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  Eigen::Vector3d gravity = Eigen::Vector3d(0.0, 0.0, -9.81);
  double catch_radius_m = 0.05;
};

class Ball {
 public:
  explicit Ball(const BallConfig& config);

  // Advances the flight by dt_s and checks the catch against the hand at the end of the step.
  // A caught ball moves with the hand from then on.
  void step(double dt_s, const Eigen::Vector3d& hand_position);

  const Eigen::Vector3d& position() const { return position_; }
  const Eigen::Vector3d& velocity() const { return velocity_; }
  double t_s() const { return t_s_; }
  bool caught() const { return caught_; }
  double caught_at_s() const { return caught_at_s_; }

 private:
  BallConfig config_;
  Eigen::Vector3d position_;
  Eigen::Vector3d velocity_;
  double t_s_ = 0.0;
  bool caught_ = false;
  double caught_at_s_ = 0.0;
};

}  // namespace bead::engine
