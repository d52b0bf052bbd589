#include "engine/therapy/trial_tracker.hpp"

#include <algorithm>
#include <cmath>

namespace bead::engine {

void TrialTracker::reserve(std::size_t max_ticks_per_trial) {
  speeds_.assign(max_ticks_per_trial, 0.0f);
}

void TrialTracker::begin(const Movement& movement) {
  record_ = TrialRecord{};
  record_.index = movement.index;
  record_.exercise_index = movement.exercise_index;
  record_.repetition = movement.repetition;
  record_.is_return = movement.is_return;
  record_.kind = movement.kind;
  record_.mode = movement.mode;
  record_.from = movement.path.start();
  record_.target = movement.path.end();
  record_.planned_duration_s = movement.path.duration_s();
  record_.start_s = movement.start_s;
  count_ = 0;
  sum_sq_ = 0.0;
  active_ = true;
}

void TrialTracker::add(const Sample& sample) {
  const double distance = (sample.hand_position - sample.bead_position).norm();
  sum_sq_ += distance * distance;
  record_.max_hand_bead_m = std::max(record_.max_hand_bead_m, distance);
  const double speed = sample.hand_velocity.norm();
  record_.peak_speed_m_per_s = std::max(record_.peak_speed_m_per_s, speed);
  if (count_ == 0) first_t_s_ = sample.t_s;
  if (count_ == 1) dt_estimate_s_ = sample.t_s - first_t_s_;
  if (count_ > 0)
    record_.assist_impulse_ns += sample.command_force.norm() * (sample.t_s - last_.t_s);
  last_ = sample;
  // A trial held paused for longer than its buffer keeps its earlier speeds only.
  if (count_ < speeds_.size()) speeds_[count_] = static_cast<float>(speed);
  ++count_;
}

TrialRecord TrialTracker::finish(TrialOutcome outcome) {
  TrialRecord r = record_;
  const Sample& last = last_;
  r.outcome = outcome;
  r.completed = outcome != TrialOutcome::aborted;
  r.end_s = last.t_s;
  if (count_ > 0) r.start_s = first_t_s_;  // session time, as in the telemetry
  const std::size_t n = std::min(count_, speeds_.size());
  if (count_ > 0) r.rms_hand_bead_m = std::sqrt(sum_sq_ / static_cast<double>(count_));
  r.endpoint_error_m = (last.hand_position - r.target).norm();
  // Movement onset and offset: first and last sample at or above 5% of the peak speed.
  const auto threshold = static_cast<float>(0.05 * r.peak_speed_m_per_s);
  std::size_t onset = n, offset = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (speeds_[i] >= threshold && r.peak_speed_m_per_s > 0.0) {
      if (onset == n) onset = i;
      offset = i;
    }
  }
  if (onset < n) r.movement_time_s = static_cast<double>(offset - onset) * dt_estimate_s_;
  active_ = false;
  return r;
}

}  // namespace bead::engine
