#include "engine/sim/patient_motor.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace bead::engine {
namespace {

// A push below this is the patient holding still, not working: it does not tire.
constexpr double kPushingThresholdN = 0.5;
// Catching (after Fligge): the predictive sub-movement covers this share of the way and of the
// time to the interception point; interception is planned at least this far ahead.
constexpr double kPredictiveShare = 0.85;
constexpr double kMinCatchTimeS = 0.25;
constexpr double kLookAheadS = 2.0;

Eigen::Vector3d ball_at(const PatientCue& cue, double t_s) {
  const double t = t_s - cue.ball_launch_s;
  return cue.ball.position + cue.ball.velocity * t + 0.5 * t * t * cue.ball.gravity;
}

}  // namespace

PatientMotor::PatientMotor(const PatientModel& model) : model_(model), random_state_(model.seed) {
  // A random direction, uniform on the sphere, and a phase: fixed for the session.
  const double z = 2.0 * uniform() - 1.0;
  const double azimuth = 2.0 * std::numbers::pi * uniform();
  const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
  tremor_direction_ = Eigen::Vector3d(r * std::cos(azimuth), r * std::sin(azimuth), z);
  tremor_phase_ = 2.0 * std::numbers::pi * uniform();
}

double PatientMotor::uniform() {
  // splitmix64: the same sequence on every platform, unlike the std distributions.
  std::uint64_t x = (random_state_ += 0x9E3779B97F4A7C15ULL);
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  x ^= x >> 31;
  return static_cast<double>(x >> 11) * 0x1.0p-53;
}

double PatientMotor::effective_strength() const {
  const double worn = model_.fatigue_per_min * pushing_s_ / 60.0;
  return std::clamp(model_.strength * (1.0 - worn), 0.0, 1.0);
}

std::int32_t PatientMotor::choose(std::int32_t options) {
  if (options <= 1) return 0;
  if (human()) return -1;
  const std::uint32_t choice = choices_++;
  if (model_.intent.random) {
    return std::min(options - 1, static_cast<std::int32_t>(uniform() * options));
  }
  if (model_.intent.targets.empty()) return 0;
  const std::size_t i = std::min<std::size_t>(choice, model_.intent.targets.size() - 1);
  return std::clamp(model_.intent.targets[i], 0, options - 1);
}

Eigen::Vector3d PatientMotor::force(double t_s, double dt_s, const Eigen::Vector3d& hand_position,
                                    const Eigen::Vector3d& hand_velocity, const PatientCue& cue) {
  Eigen::Vector3d f = -model_.tone_ns_per_m * hand_velocity;
  if (model_.tremor.amplitude_n > 0.0) {
    const double w = 2.0 * std::numbers::pi * model_.tremor.frequency_hz;
    f += model_.tremor.amplitude_n * std::sin(w * t_s + tremor_phase_) * tremor_direction_;
  }
  if (human()) {
    Eigen::Vector3d push = effective_strength() * human_push_;
    const double magnitude = push.norm();
    if (magnitude > model_.input_cap_n) push *= model_.input_cap_n / magnitude;
    if (magnitude > kPushingThresholdN) pushing_s_ += dt_s;
    return f + push;
  }
  if (cue.id != cue_id_) {
    cue_id_ = cue.id;
    planned_ = false;
  }
  if (paused_ != was_paused_) {
    if (paused_) paused_local_s_ = t_s - plan_start_s_;
    if (!paused_) planned_ = false;  // the plan's times have passed: plan again from here
    was_paused_ = paused_;
  }
  effort_ =
      paused_ ? std::max(0.0, effort_ - dt_s / kRelaxS) : std::min(1.0, effort_ + dt_s / kRelaxS);
  const double strength = effective_strength();
  if (cue.id < 0 || !(strength > 0.0)) return f;
  if (!planned_) {
    if (paused_ || t_s < cue.start_s + model_.reaction_time_s) return f;
    sub_movement_ = 0;
    plan(t_s, hand_position, hand_velocity, cue);
  } else if (!paused_ && sub_movement_ == 1 && t_s >= plan_start_s_ + plan_.duration_s()) {
    plan(t_s, hand_position, hand_velocity, cue);  // at the PMV: the corrective sub-movement
  }
  const double local = paused_ ? paused_local_s_ : t_s - plan_start_s_;
  // Both hold their end after it.
  TrajectoryPoint ref = shaped_ != nullptr ? shaped_->at(local)
                                           : plan_.at(std::clamp(local, 0.0, plan_.duration_s()));
  // A shaped path or a catch may lead past the patient's reach: they follow it only that far.
  if (const double out = ref.position.norm(); out > model_.reach_m) {
    const Eigen::Vector3d radial = ref.position / out;
    ref.position = model_.reach_m * radial;
    ref.velocity -= std::max(0.0, ref.velocity.dot(radial)) * radial;
  }
  Eigen::Vector3d push = model_.tracking_stiffness_n_per_m * (ref.position - hand_position) +
                         model_.tracking_damping_ns_per_m * (ref.velocity - hand_velocity);
  const double limit = effort_ * strength * model_.max_force_n;
  const double magnitude = push.norm();
  if (magnitude > limit) push *= limit / magnitude;
  if (magnitude > kPushingThresholdN) pushing_s_ += dt_s;
  return f + push;
}

void PatientMotor::plan(double t_s, const Eigen::Vector3d& hand_position,
                        const Eigen::Vector3d& hand_velocity, const PatientCue& cue) {
  const BoundaryState from{hand_position, hand_velocity, Eigen::Vector3d::Zero()};
  BoundaryState to{cue.target, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  if (const double distance = to.p.norm(); distance > model_.reach_m)
    to.p *= model_.reach_m / distance;
  double duration = std::max(cue.duration_s, 0.05);
  if (cue.has_ball && sub_movement_ == 0) {
    // Predict where the ball passes closest to the hand, no sooner than it could get there.
    intercept_s_ = t_s + kMinCatchTimeS;
    double best = (ball_at(cue, intercept_s_) - hand_position).norm();
    for (double t = intercept_s_; t <= t_s + kLookAheadS; t += 0.005) {
      const double d = (ball_at(cue, t) - hand_position).norm();
      if (d < best) {
        best = d;
        intercept_s_ = t;
      }
    }
    const Eigen::Vector3d intercept = ball_at(cue, intercept_s_);
    to.p = hand_position + kPredictiveShare * (intercept - hand_position);
    duration = kPredictiveShare * (intercept_s_ - t_s);
    sub_movement_ = 1;
  } else if (cue.has_ball) {
    to.p = ball_at(cue, intercept_s_);
    duration = std::max(intercept_s_ - t_s, 0.05);
    sub_movement_ = 2;
  }
  plan_ = Quintic(from, to, duration);
  shaped_ = cue.has_ball ? nullptr : cue.path;
  plan_start_s_ = t_s;
  planned_ = true;
}

}  // namespace bead::engine
