#include "engine/therapy/trial_runner.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "engine/control/bead_spring.hpp"
#include "engine/control/corridor_force.hpp"
#include "engine/therapy/fork_selection.hpp"
#include "engine/therapy/intercept_plan.hpp"
#include "engine/trajectory/nearest_point.hpp"

namespace bead::engine {
namespace {

constexpr double kTareS = 0.1;             // the sensor's bias is averaged over this long
constexpr double kInitiationHoldS = 0.02;  // a selection must hold this long to count
constexpr double kSettleSpeedMPerS = 0.02;
constexpr double kMinLiveDurationS = 0.15;
// Active: the share of the path's nominal time that counts as progress, and that the hand's
// nearest point is searched around its last one.
constexpr double kProgressStep = 0.01;
constexpr double kSearchWindow = 0.15;

TrajectoryPoint resting_at(const Eigen::Vector3d& p) {
  TrajectoryPoint rest;
  rest.position = p;
  return rest;
}

BeadSpringConfig spring_of(const Movement& m, double assistance, double stiffness_n_per_m) {
  return BeadSpringConfig{stiffness_n_per_m, m.damping_ns_per_m, assistance};
}

bool waits_for_patient(const Movement& m) {
  return waits_for_initiation(m.kind, m.mode);
}

}  // namespace

TrajectoryPoint TrialRunner::LivePath::at(double t_s) const {
  if (planned == nullptr) {
    const double d = quintic.duration_s();
    if (t_s >= d) return resting_at(quintic.at(d).position);
    return quintic.at(std::max(t_s, 0.0));
  }
  TrajectoryPoint p = planned->at(t_s);
  const double d = planned->duration_s();
  if (offset.isZero(0.0) || t_s >= d || !(d > 0.0)) return p;
  if (t_s <= 0.0) {
    p.position += offset;
    return p;
  }
  // The start offset fades out with a minimum-jerk profile (Fligge eq 3) over the movement.
  const Derivatives s = min_jerk_in_e(t_s / d, 1.0 / d);
  p.position += (1.0 - s.value) * offset;
  p.velocity -= s.d1 * offset;
  p.acceleration -= s.d2 * offset;
  p.jerk -= s.d3 * offset;
  return p;
}

double TrialRunner::LivePath::duration_s() const {
  return planned != nullptr ? planned->duration_s() : quintic.duration_s();
}

TrialRunner::TrialRunner(const MovementSchedule& schedule)
    : schedule_(schedule), hold_(schedule.home), origin_(schedule.home) {}

bool TrialRunner::adapts(const Movement& m) const {
  return m.adaptation.enabled && m.mode != TherapyMode::passive &&
         static_cast<std::size_t>(m.exercise_index) < assistance_.size();
}

double TrialRunner::assistance_of(const Movement& m) const {
  if (m.is_transfer) return m.assistance;
  const auto e = static_cast<std::size_t>(m.exercise_index);
  double a = m.assistance;
  if (adapts(m)) {
    a = m.is_return ? reach_assistance_[e] : assistance_[e].assistance;
  } else if (e < live_assistance_.size() && !std::isnan(live_assistance_[e])) {
    a = live_assistance_[e];
  }
  if (m.exercise_index == ramp_exercise_ && ramp_t_s_ < kAssistanceRampS)
    a = ramp_from_ + (a - ramp_from_) * (ramp_t_s_ / kAssistanceRampS);
  return a;
}

std::optional<double> TrialRunner::set_assistance(double assistance) {
  if (done()) return std::nullopt;
  const Movement& m = movement();
  const auto e = static_cast<std::size_t>(m.exercise_index);
  if (e >= live_assistance_.size()) return std::nullopt;
  const double from = assistance_of(m);
  double a = std::clamp(assistance, 0.0, 1.0);
  AssistanceState& state = assistance_[e];
  if (adapts(m)) {
    a = std::clamp(a, m.adaptation.min_assistance, m.adaptation.max_assistance);
    state.assistance = a;
    state.successes = 0;
    reach_assistance_[e] = a;
  } else {
    live_assistance_[e] = a;
  }
  if (tracking_ && !m.is_transfer) {
    // The running trial ends with it: its record says so.
    tracker_.record().assistance = a;
    tracker_.record().assistance_change = AssistanceChange::therapist;
  } else {
    state.change = AssistanceChange::therapist;  // said by the exercise's next reach
  }
  ramp_exercise_ = m.exercise_index;
  ramp_from_ = from;
  ramp_t_s_ = 0.0;
  return a;
}

double TrialRunner::stiffness_of(const Movement& m) const {
  const auto e = static_cast<std::size_t>(m.exercise_index);
  if (m.is_transfer || e >= stiffness_scale_.size()) return m.stiffness_n_per_m;
  double scale = stiffness_scale_[e];
  if (m.exercise_index == stiffness_ramp_exercise_ && stiffness_ramp_t_s_ < kAssistanceRampS)
    scale = stiffness_ramp_from_ +
            (scale - stiffness_ramp_from_) * (stiffness_ramp_t_s_ / kAssistanceRampS);
  return scale * m.stiffness_n_per_m;
}

std::optional<double> TrialRunner::set_stiffness_scale(double scale) {
  if (done()) return std::nullopt;
  const Movement& m = movement();
  const auto e = static_cast<std::size_t>(m.exercise_index);
  if (e >= stiffness_scale_.size()) return std::nullopt;
  const double from = stiffness_of(m) / std::max(m.stiffness_n_per_m, 1e-9);
  stiffness_scale_[e] = std::clamp(scale, kMinStiffnessScale, 1.0);
  stiffness_ramp_exercise_ = m.exercise_index;
  stiffness_ramp_from_ = m.stiffness_n_per_m > 0.0 ? from : stiffness_scale_[e];
  stiffness_ramp_t_s_ = 0.0;
  return stiffness_scale_[e] * m.stiffness_n_per_m;
}

void TrialRunner::reserve(double dt_s) {
  // The longest window a trial can have, with room for pauses; a longer one keeps its earliest
  // speeds only (TrialTracker).
  double longest = 0.0;
  for (const Movement& m : schedule_.movements) {
    double window = m.path.duration_s() + MovementSchedule::kSettleS;
    if (waits_for_patient(m)) window += m.initiation_timeout_s;
    if (m.mode == TherapyMode::active) window = std::max(window, m.movement_timeout_s);
    if (m.has_ball) window = m.ball_window_s + m.initiation_timeout_s;
    longest = std::max(longest, window);
  }
  longest = std::min(longest + 20.0 * 0.6, 300.0);
  tracker_.reserve(static_cast<std::size_t>(std::ceil(longest / dt_s)) + 16);
  // Each adapting exercise starts at its own assistance, within the rule's bounds.
  std::size_t exercises = 0;
  for (const Movement& m : schedule_.movements)
    exercises = std::max(exercises, static_cast<std::size_t>(m.exercise_index) + 1);
  assistance_.assign(exercises, AssistanceState{});
  reach_assistance_.assign(exercises, 1.0);
  live_assistance_.assign(exercises, std::numeric_limits<double>::quiet_NaN());
  stiffness_scale_.assign(exercises, 1.0);
  for (const Movement& m : schedule_.movements) {
    const auto e = static_cast<std::size_t>(m.exercise_index);
    if (m.is_return || m.mode == TherapyMode::passive) continue;
    const double a = m.adaptation.enabled ? std::clamp(m.assistance, m.adaptation.min_assistance,
                                                       m.adaptation.max_assistance)
                                          : m.assistance;
    assistance_[e].assistance = a;
    reach_assistance_[e] = a;
  }
}

void TrialRunner::set_intended(std::int32_t target) {
  tracker_.record().intended_target = target;
  cue_.target = movement().option(static_cast<std::size_t>(target));
}

void TrialRunner::begin_trial(double now_s, const DeviceState& hand, Guidance& g) {
  const Movement& m = movement();
  tracker_.begin(m);
  tracking_ = true;
  TrialRecord& record = tracker_.record();
  record.assistance = assistance_of(m);
  if (!m.is_return) {
    AssistanceState& state = assistance_[static_cast<std::size_t>(m.exercise_index)];
    record.assistance_change = state.change;
    state.change = AssistanceChange::none;
    if (adapts(m)) reach_assistance_[static_cast<std::size_t>(m.exercise_index)] = state.assistance;
  }
  origin_ = hold_;  // where the bead rests: the planned start, or where the last movement ended
  selected_ = 0;
  // A fork's choice is not made yet.
  tracker_.record().selected_target = m.option_count() > 1 ? -1 : 0;
  cue_ = PatientCue{};
  cue_.id = m.index;
  cue_.start_s = now_s;
  cue_.target = m.path.end();
  cue_.duration_s = m.has_ball ? m.intercept_s : m.path.duration_s();
  if (m.keeps_shape) cue_.path = &m.path;
  if (m.has_ball) {
    ball_ = Ball(m.ball);
    cue_.has_ball = true;
    cue_.ball = m.ball;
    cue_.ball_launch_s = now_s;
  }
  g.new_cue = true;
  trial_t_s_ = 0.0;
  phase_t_s_ = 0.0;
  tare_sum_.setZero();
  tare_t_s_ = 0.0;
  candidate_ = -1;
  if (waits_for_patient(m)) {
    phase_ = Phase::waiting;
  } else {
    start_moving(hand, 0, false);
  }
}

void TrialRunner::start_moving(const DeviceState& hand, std::int32_t target, bool robot_initiated) {
  const Movement& m = movement();
  selected_ = target;
  TrialRecord& r = tracker_.record();
  r.selected_target = target;
  r.robot_initiated = robot_initiated;
  r.initiation_s = trial_t_s_;
  r.from = origin_;
  r.target = m.option(static_cast<std::size_t>(target));
  phase_ = Phase::moving;
  phase_t_s_ = 0.0;
  progress_s_ = last_progress_s_ = last_progress_at_s_ = 0.0;
  stalled_ = false;
  // The planned path, from where the bead is (passive, active, and shaped paths when assisted:
  // the robot held the hand at their start until the patient initiated).
  if (m.mode != TherapyMode::active_assisted || m.keeps_shape) {
    path_.planned = &m.option_path(static_cast<std::size_t>(target));
    path_.offset = origin_ - path_.planned->start();
    return;
  }
  // From the hand's state: a general quintic (Fligge eq 6) when it is already moving; to an
  // intercept, timed to meet the ball.
  path_.planned = nullptr;
  const BoundaryState from{hand.position, hand.velocity, Eigen::Vector3d::Zero()};
  double duration = m.path.duration_s();
  if (m.has_ball) duration = m.intercept_s - trial_t_s_;
  path_.quintic =
      Quintic(from, BoundaryState{r.target, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()},
              std::max(duration, kMinLiveDurationS));
}

void TrialRunner::finish_trial(TrialOutcome outcome, const Eigen::Vector3d& hold, Guidance& g) {
  finished_ = tracker_.finish(outcome);
  tracking_ = false;
  g.trial_finished = true;
  const Movement& m = movement();
  if (adapts(m) && !m.is_return) {
    AssistanceState& state = assistance_[static_cast<std::size_t>(m.exercise_index)];
    state = next_assistance(m.adaptation, state, finished_);
  }
  hold_ = hold;
  phase_ = Phase::rest;
  phase_t_s_ = 0.0;
  cue_.id = -1;
  ++index_;
}

bool TrialRunner::abort() {
  if (!tracking_) return false;
  // A trial whose movement had finished counts as reached; its settling was cut short.
  const bool moved = phase_ == Phase::settling;
  finished_ = tracker_.finish(moved ? TrialOutcome::reached : TrialOutcome::aborted);
  tracking_ = false;
  return true;
}

std::int32_t TrialRunner::detect_initiation(const DeviceState& hand, double plan_dt_s) {
  if (tare_t_s_ < kTareS) {
    tare_sum_ += hand.interaction_force * plan_dt_s;
    tare_t_s_ += plan_dt_s;
    if (tare_t_s_ >= kTareS) tare_ = tare_sum_ / tare_t_s_;
    return -1;
  }
  const Movement& m = movement();
  // One target unless a fork (for an intercept, where the plan meets the ball).
  const Eigen::Vector3d single = m.path.end();
  const Eigen::Vector3d* targets = m.offered.empty() ? &single : m.offered.data();
  const ForkSelection s = select_fork_target(origin_, targets, m.option_count(),
                                             hand.interaction_force - tare_, m.force_threshold_n);
  if (s.target != candidate_) {
    candidate_ = s.target;
    candidate_t_s_ = 0.0;
    return -1;
  }
  if (candidate_ < 0) return -1;
  candidate_t_s_ += plan_dt_s;
  return candidate_t_s_ >= kInitiationHoldS ? candidate_ : -1;
}

void TrialRunner::follow_progress(const DeviceState& hand, Guidance& g) {
  const Movement& m = movement();
  const double d = path_.duration_s();
  progress_s_ = nearest_path_parameter([this](double u) { return path_.at(u).position; }, d,
                                       hand.position, progress_s_, kSearchWindow * d);
  g.bead = resting_at(path_.at(progress_s_).position);
  const CorridorConfig corridor{m.corridor_m, stiffness_of(m), m.damping_ns_per_m,
                                assistance_of(m)};
  g.force_n = corridor_force(corridor, g.bead.position, hand.position, hand.velocity);
  if (progress_s_ > last_progress_s_ + kProgressStep * d) {
    last_progress_s_ = progress_s_;
    last_progress_at_s_ = phase_t_s_;
    stalled_ = false;
  } else if (!stalled_ && phase_t_s_ - last_progress_at_s_ >= m.stall_s) {
    stalled_ = true;
    ++tracker_.record().stalls;
    g.stall_s = phase_t_s_ - last_progress_at_s_;
  }
}

void TrialRunner::guide_moving(const DeviceState& hand, double clock_rate, Guidance& g) {
  const Movement& m = movement();
  if (m.mode == TherapyMode::active) {
    follow_progress(hand, g);
    return;
  }
  // The plan clock runs at clock_rate (eased to 0 on pause, back to 1 on resume): the bead's
  // derivatives follow by the chain rule (the rate's own derivative is small and left out).
  TrajectoryPoint p = path_.at(phase_t_s_);
  p.velocity *= clock_rate;
  p.acceleration *= clock_rate * clock_rate;
  p.jerk *= clock_rate * clock_rate * clock_rate;
  g.bead = p;
  g.force_n = bead_spring_force(spring_of(m, assistance_of(m), stiffness_of(m)), p, hand);
}

void TrialRunner::advance(double now_s, double plan_dt_s, const DeviceState& hand, Guidance& g) {
  const Movement& m = movement();
  switch (phase_) {
    case Phase::rest:
      if (phase_t_s_ >= m.rest_s) begin_trial(now_s, hand, g);
      break;
    case Phase::waiting: {
      const std::int32_t initiated = detect_initiation(hand, plan_dt_s);
      // An assisted intercept must start in time to meet the ball.
      const double deadline = m.has_ball ? std::min(m.initiation_timeout_s,
                                                    m.intercept_s - InterceptSearch{}.min_lead_s)
                                         : m.initiation_timeout_s;
      if (initiated >= 0) {
        start_moving(hand, initiated, false);
      } else if (m.mode == TherapyMode::active_assisted && trial_t_s_ >= deadline) {
        start_moving(hand, 0, true);  // the robot starts the movement itself
      }
      break;
    }
    case Phase::moving:
      if (m.mode != TherapyMode::active && phase_t_s_ >= path_.duration_s() && !m.has_ball) {
        phase_ = Phase::settling;
        phase_t_s_ = 0.0;
      }
      break;
    case Phase::settling:
      break;
  }
}

void TrialRunner::guide(const DeviceState& hand, double clock_rate, bool holding, Guidance& g) {
  const Movement& m = movement();
  if (phase_ == Phase::rest) {
    g.force_n = bead_spring_force(spring_of(m, assistance_of(m), stiffness_of(m)), g.bead, hand);
  } else if (phase_ == Phase::waiting) {
    // The robot holds the hand at the start: the force sensor reads the patient's push alone
    // (an active fork too: only once the choice is made does the robot let go).
    g.bead = resting_at(origin_);
    g.force_n = bead_spring_force(spring_of(m, assistance_of(m), stiffness_of(m)), g.bead, hand);
  } else if (phase_ == Phase::moving || m.mode == TherapyMode::active) {
    guide_moving(hand, clock_rate, g);
  } else {
    g.bead = resting_at(path_.end());
    g.force_n = bead_spring_force(spring_of(m, assistance_of(m), stiffness_of(m)), g.bead, hand);
  }
  // An active movement pauses by holding the hand where it was when the pause began, the spring
  // stiffening from the exercise's assistance to full as the plan clock eases to a standstill,
  // so the hold's force ramps in (the others hold it at their bead, which stands still).
  if (holding && m.mode == TherapyMode::active && phase_ != Phase::rest &&
      phase_ != Phase::waiting) {
    BeadSpringConfig hold = spring_of(m, assistance_of(m), stiffness_of(m));
    hold.assistance += (1.0 - hold.assistance) * (1.0 - clock_rate);
    g.force_n = bead_spring_force(hold, resting_at(pause_hold_), hand);
  }
}

void TrialRunner::decide(const DeviceState& hand, Guidance& g) {
  const Movement& m = movement();
  const Eigen::Vector3d target = m.option(static_cast<std::size_t>(selected_));
  const double to_target = (hand.position - target).norm();
  if (m.has_ball && tracking_) {
    if (ball_.caught()) {
      finish_trial(TrialOutcome::caught, hand.position, g);
    } else if (trial_t_s_ >= m.ball_window_s) {
      finish_trial(TrialOutcome::missed, hand.position, g);
    }
  } else if (phase_ == Phase::settling) {
    const bool settled =
        to_target <= m.target_radius_m && hand.velocity.norm() <= kSettleSpeedMPerS;
    if (settled || phase_t_s_ >= MovementSchedule::kSettleS) {
      // An active movement ends where the patient stopped; the next one starts from there.
      const Eigen::Vector3d hold = m.mode == TherapyMode::active ? hand.position : path_.end();
      finish_trial(to_target <= m.target_radius_m ? TrialOutcome::reached : TrialOutcome::timed_out,
                   hold, g);
    }
  } else if (phase_ == Phase::moving && m.mode == TherapyMode::active) {
    // Reached when the hand is at the target and its nearest path point too (not at a point of
    // the path that passes close to the target earlier on).
    if (to_target <= m.target_radius_m && (g.bead.position - target).norm() <= m.target_radius_m) {
      phase_ = Phase::settling;  // the patient comes to rest on the target, still unguided
      phase_t_s_ = 0.0;
    } else if (trial_t_s_ >= m.movement_timeout_s) {
      finish_trial(TrialOutcome::timed_out, hand.position, g);
    }
  } else if (phase_ == Phase::waiting && m.mode == TherapyMode::active &&
             trial_t_s_ >= m.movement_timeout_s) {
    finish_trial(TrialOutcome::timed_out, origin_, g);  // no choice was made
  }
}

Guidance TrialRunner::step(double now_s, double plan_dt_s, double clock_rate, bool holding,
                           const DeviceState& hand) {
  Guidance g;
  g.bead = resting_at(hold_);
  if (holding && !was_holding_) pause_hold_ = hand.position;
  was_holding_ = holding;
  if (done()) {
    g.force_n = bead_spring_force(BeadSpringConfig{}, g.bead, hand);
    return g;
  }
  g.force_cap_n = movement().force_cap_n;
  phase_t_s_ += plan_dt_s;
  ramp_t_s_ += plan_dt_s;
  stiffness_ramp_t_s_ += plan_dt_s;
  if (tracking_) trial_t_s_ += plan_dt_s;
  if (cue_.has_ball && tracking_) ball_.step(plan_dt_s, hand.position);
  // While paused nothing begins or ends: the phase's guidance holds the hand.
  if (!holding) advance(now_s, plan_dt_s, hand, g);
  if (tracking_) g.trial_index = movement().index;
  guide(hand, clock_rate, holding, g);
  if (!holding && tracking_) decide(hand, g);
  return g;
}

void TrialRunner::record(const Sample& sample) {
  if (tracking_ && sample.trial_index == tracker_.index()) tracker_.add(sample);
}

}  // namespace bead::engine
