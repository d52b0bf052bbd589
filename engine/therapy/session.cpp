#include "engine/therapy/session.hpp"

#include <algorithm>
#include <cmath>

#include "engine/sim/simulated_haptic_master.hpp"

namespace bead::engine {
// No device yet: attach() builds the simulated one.
Session::Session(SessionConfig config, MovementSchedule schedule, PatientModel patient)
    : Session(std::move(config), std::move(schedule), std::unique_ptr<HapticDevice>()) {
  patient_motor_.emplace(patient);
  config_.arm.weight_support = patient.weight_support;
}

Session::Session(SessionConfig config, MovementSchedule schedule,
                 std::unique_ptr<HapticDevice> device)
    : config_(std::move(config)),
      schedule_(std::move(schedule)),
      runner_(schedule_),
      dt_s_(1.0 / config_.control_rate_hz),
      device_(std::move(device)),
      samples_(std::make_unique<SampleRing>()),
      trials_(std::make_unique<TrialRing>()),
      events_(std::make_unique<EventRing>()) {
  bead_.position = schedule_.home;
}

Session::~Session() = default;

void Session::release_rings() {
  if (!finished()) return;
  samples_.reset();
  trials_.reset();
  events_.reset();
}

void Session::attach() {
  if (attached_) return;
  if (!device_) {
    ode_thread_init();
    auto simulated =
        std::make_unique<SimulatedHapticMaster>(config_.robot, config_.arm, schedule_.home);
    patient_arm_ = simulated.get();
    device_ = std::move(simulated);
  }
  device_->set_enabled(true);
  runner_.reserve(dt_s_);
  attached_ = true;
}

namespace {
std::int64_t steady_ns(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(t.time_since_epoch()).count();
}
}  // namespace

std::optional<std::chrono::nanoseconds> Session::estop_latency() const {
  const auto honoured = estop_honoured_ns_.load(std::memory_order_acquire);
  if (honoured == 0) return std::nullopt;
  return std::chrono::nanoseconds(honoured - estop_requested_ns_.load(std::memory_order_relaxed));
}

Status Session::request(SessionCommand command,
                        std::chrono::steady_clock::time_point requested_at) {
  if (requested_at == std::chrono::steady_clock::time_point{})
    requested_at = std::chrono::steady_clock::now();
  std::lock_guard lock(request_mutex_);
  const SessionState actual = state();
  const SessionState from = is_terminal(actual) ? actual : target_state();
  const auto next = transition(from, command);
  if (!next) {
    return Error{engine::ErrorCode::invalid_transition,
                 "cannot " + std::string(to_string(command)) + " a session that is " +
                     std::string(to_string(from)),
                 ""};
  }
  if (command == SessionCommand::estop && estop_requested_ns_.load() == 0)
    estop_requested_ns_.store(steady_ns(requested_at), std::memory_order_relaxed);
  // Release: a tick that sees the new target sees the request time too.
  target_.store(*next, std::memory_order_release);
  return Ok{};
}

void Session::apply_commands() {
  // The tick goes straight to the state the requests lead to, so commands that arrive within
  // one period (start then e-stop, pause then resume) act as a whole, in the order they were
  // accepted. A session that ended on its own (completed, breakaway) stays ended.
  const SessionState target = target_.load(std::memory_order_acquire);
  if (target != state() && !is_terminal(state())) enter(target);
}

void Session::emit(const SessionEvent& event) {
  // Safety events are dropped once the ring is three-quarters full, so that state changes (and
  // telemetry_overflow) always fit.
  const bool safety = event.kind == SessionEventKind::force_clamped ||
                      event.kind == SessionEventKind::speed_limited ||
                      event.kind == SessionEventKind::workspace_wall;
  if (safety && events_->size_approx() >= EventRing::capacity() * 3 / 4) return;
  events_->push(event);
}

void Session::apply_human_input(double now_s) {
  // The screen's socket opening and closing: one event per tick at most, openings first.
  const std::uint32_t connects = human_input_.connects();
  const std::uint32_t disconnects = human_input_.disconnects();
  if (connects != input_connects_seen_ || disconnects != input_disconnects_seen_) {
    const bool opened = connects != input_connects_seen_;
    (opened ? input_connects_seen_ : input_disconnects_seen_) += 1;
    const double open = static_cast<double>(input_connects_seen_ - input_disconnects_seen_);
    emit(SessionEvent{now_s,
                      opened ? SessionEventKind::input_connected : SessionEventKind::input_ended,
                      state_.load(std::memory_order_relaxed), open});
  }
  human_input_.read(human_reading_);
  const std::uint64_t now = ticks_.load(std::memory_order_relaxed);
  const auto max_age =
      static_cast<std::uint64_t>(std::ceil(kHumanInputMaxAgeS * config_.control_rate_hz));
  const bool fresh =
      human_input_.connected() && human_reading_.written && human_reading_.at_tick + max_age >= now;
  patient_motor_->set_human_push(fresh ? human_reading_.force_n : Eigen::Vector3d::Zero());
  applied_input_seq_ = fresh ? human_reading_.seq : -1;
}

void Session::report_overflow_run() {
  // One event per run of lost samples, when the run ends: its start time and its length.
  if (overflow_run_ == 0) return;
  emit(SessionEvent{overflow_run_t_s_, SessionEventKind::telemetry_overflow, state(),
                    static_cast<double>(overflow_run_)});
  overflow_run_ = 0;
}

double Session::t_s() const {
  const std::uint64_t ticks = is_terminal(state()) ? end_ticks_.load(std::memory_order_relaxed)
                                                   : ticks_.load(std::memory_order_relaxed);
  return static_cast<double>(ticks) * dt_s_;
}

double Session::active_s() const {
  const std::uint64_t ticks = is_terminal(state()) ? end_ticks_.load(std::memory_order_relaxed)
                                                   : ticks_.load(std::memory_order_relaxed);
  return static_cast<double>(ticks - paused_ticks_.load(std::memory_order_relaxed)) * dt_s_;
}

void Session::enter(SessionState next) {
  if (next == state()) return;
  // The bead is at rest at the start: the plan clock starts at full rate.
  if (state() == SessionState::created) ramp_ = clock_rate_ = 1.0;
  const std::uint64_t now = ticks_.load(std::memory_order_relaxed);
  if (is_terminal(next)) end_ticks_.store(now, std::memory_order_relaxed);
  state_.store(next, std::memory_order_release);
  // A state change's value is the session clock (active time) when it happened.
  emit(SessionEvent{static_cast<double>(now) * dt_s_, SessionEventKind::state_changed, next,
                    active_s()});
  if (is_terminal(next)) {
    device_->set_enabled(false);
    run_out_ticks_left_ = next == SessionState::completed
                              ? 0
                              : static_cast<std::uint64_t>(std::llround(config_.run_out_s / dt_s_));
    if (runner_.abort()) push_trial(runner_.finished_trial());
  }
}

void Session::advance_clock_rate() {
  // Ease the plan clock with a minimum-jerk profile over pause_ramp_s, so pausing and resuming
  // in mid-movement never steps the bead's velocity.
  const double target = state() == SessionState::running ? 1.0 : 0.0;
  const double step = dt_s_ / std::max(config_.pause_ramp_s, dt_s_);
  ramp_ = target > ramp_ ? std::min(1.0, ramp_ + step) : std::max(0.0, ramp_ - step);
  clock_rate_ = ramp_ * ramp_ * ramp_ * (10.0 - 15.0 * ramp_ + 6.0 * ramp_ * ramp_);
}

void Session::push_trial(const TrialRecord& trial) {
  trials_->push(trial);
  if (trial.completed) trials_completed_.fetch_add(1, std::memory_order_relaxed);
}

void Session::report_safety(unsigned flags, double requested_n, double speed, double wall_depth_m) {
  const unsigned rising = flags & ~last_safety_flags_;
  last_safety_flags_ = flags;
  if (rising & kForceClamped)
    emit(SessionEvent{t_s(), SessionEventKind::force_clamped, state(), requested_n});
  if (rising & kSpeedLimited)
    emit(SessionEvent{t_s(), SessionEventKind::speed_limited, state(), speed});
  if (rising & kWorkspaceWall)
    emit(SessionEvent{t_s(), SessionEventKind::workspace_wall, state(), wall_depth_m});
}

void Session::tick() {
  if (!attached_ || finished()) return;
  HapticDevice& device = *device_;
  const bool was_terminal = is_terminal(state());
  apply_commands();
  const SessionState current = state();
  const bool terminal = is_terminal(current);
  // The tick that honours an e-stop: from here on the robot commands no force. One clock read
  // in the session's life.
  if (terminal && !was_terminal && current == SessionState::aborted &&
      estop_requested_ns_.load(std::memory_order_relaxed) != 0)
    estop_honoured_ns_.store(steady_ns(std::chrono::steady_clock::now()),
                             std::memory_order_release);

  const DeviceState before = device.read();
  const double now_s = static_cast<double>(ticks_.load(std::memory_order_relaxed)) * dt_s_;
  Guidance guidance;
  if (!terminal) {
    advance_clock_rate();
    if (auto change = live_assistance_.take(live_assistance_seen_)) {
      if (auto applied = runner_.set_assistance(change->value))
        emit(SessionEvent{now_s, SessionEventKind::assistance_changed, current, *applied,
                          change->by_user});
    }
    if (auto change = live_stiffness_.take(live_stiffness_seen_)) {
      if (auto applied = runner_.set_stiffness_scale(change->value))
        emit(SessionEvent{now_s, SessionEventKind::stiffness_changed, current, *applied,
                          change->by_user});
    }
    guidance = runner_.step(now_s, clock_rate_ * dt_s_, clock_rate_,
                            current == SessionState::paused, before);
    bead_ = guidance.bead;
    if (guidance.new_cue) {
      const Movement& m = schedule_.movements[static_cast<std::size_t>(guidance.trial_index)];
      // A single target is meant; of a fork's, the simulated patient's intent (unknown without
      // one).
      std::int32_t intended = 0;
      if (m.option_count() > 1)
        intended = patient_motor_
                       ? patient_motor_->choose(static_cast<std::int32_t>(m.option_count()))
                       : -1;
      runner_.set_intended(intended);
    }
    if (guidance.stall_s > 0.0)
      emit(SessionEvent{now_s, SessionEventKind::stall, current, guidance.stall_s});
  }
  if (patient_arm_ != nullptr) patient_motor_->set_paused(current == SessionState::paused);
  if (patient_arm_ != nullptr && patient_motor_->human()) apply_human_input(now_s);
  if (patient_arm_ != nullptr)
    patient_arm_->set_patient_force(
        patient_motor_->force(now_s, dt_s_, before.position, before.velocity, runner_.cue()));
  Eigen::Vector3d requested = terminal ? Eigen::Vector3d::Zero() : guidance.force_n;
  // The device's limits, its force cap lowered by the exercise's.
  SafetyLimits limits = device_safety_limits(config_.robot);
  limits.force_cap_n = std::min(limits.force_cap_n, guidance.force_cap_n);
  // The soft wall pushes back within its margin of a workspace limit, before the force cap.
  const WallForce wall =
      workspace_wall_force(config_.robot, config_.wall, before.position, before.velocity);
  requested += wall.force_n;
  SafeCommand command = apply_safety_limits(limits, before, requested);
  if (wall.penetration_m > 0.0) command.flags |= kWorkspaceWall;
  const Eigen::Vector3d force = terminal ? Eigen::Vector3d::Zero() : command.force_n;
  device.command_force(force);
  device.step(dt_s_);
  const DeviceState after = device.read();

  Sample sample;
  sample.t_s = now_s;
  sample.hand_position = after.position;
  sample.hand_velocity = after.velocity;
  sample.interaction_force = after.interaction_force;
  sample.bead_position = bead_.position;
  sample.command_force = force;
  sample.trial_index = terminal ? -1 : guidance.trial_index;
  sample.state = current;
  sample.safety_flags = static_cast<std::uint8_t>(terminal ? 0u : command.flags);
  sample.input_seq = applied_input_seq_;

  if (!terminal)
    report_safety(command.flags, command.requested_force_n, before.velocity.norm(),
                  wall.penetration_m);
  if (!terminal && clock_rate_ > 0.0) runner_.record(sample);
  if (samples_->push(sample)) {
    report_overflow_run();
  } else {
    sample_overflows_.fetch_add(1, std::memory_order_relaxed);
    if (overflow_run_ == 0) overflow_run_t_s_ = sample.t_s;
    ++overflow_run_;
  }
  ticks_.fetch_add(1, std::memory_order_relaxed);
  if (current == SessionState::paused) paused_ticks_.fetch_add(1, std::memory_order_relaxed);
  // After the sample: the tick that ends a trial still carries its index, and a reader that sees
  // the record must already be able to see every sample of it.
  if (guidance.trial_finished) push_trial(runner_.finished_trial());

  if (!terminal) {
    if (runner_.done()) {
      enter(SessionState::completed);
    } else if (patient_arm_ != nullptr && patient_arm_->broke_away()) {
      emit(SessionEvent{sample.t_s, SessionEventKind::breakaway, current,
                        after.interaction_force.norm()});
      enter(SessionState::aborted);
    }
  }
  if (terminal && run_out_ticks_left_ > 0) --run_out_ticks_left_;
  if (is_terminal(state()) && run_out_ticks_left_ == 0) {
    report_overflow_run();
    finished_.store(true, std::memory_order_release);
  }
}

}  // namespace bead::engine
