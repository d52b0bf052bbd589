#include "engine/sim/ball.hpp"

namespace bead::engine {

Ball::Ball(const BallConfig& config)
    : config_(config), position_(config.position), velocity_(config.velocity) {}

void Ball::step(double dt_s, const Eigen::Vector3d& hand_position) {
  if (!(dt_s > 0.0)) return;
  t_s_ += dt_s;
  if (caught_) {
    velocity_ = (hand_position - position_) / dt_s;
    position_ = hand_position;
    return;
  }
  // Under constant gravity this update is exact: p(t) = p0 + v0 t + g t^2 / 2 at every step.
  position_ += velocity_ * dt_s + 0.5 * dt_s * dt_s * config_.gravity;
  velocity_ += config_.gravity * dt_s;
  if ((position_ - hand_position).norm() <= config_.catch_radius_m) {
    caught_ = true;
    caught_at_s_ = t_s_;
  }
}

}  // namespace bead::engine
