#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>

#include "engine/control/safety_limits.hpp"
#include "engine/control/workspace_wall.hpp"
#include "engine/core/result.hpp"
#include "engine/core/spsc_ring.hpp"
#include "engine/device/haptic_device.hpp"
#include "engine/device/robot_config.hpp"
#include "engine/device/simulated_patient_arm.hpp"
#include "engine/sim/patient_arm_config.hpp"
#include "engine/sim/patient_motor.hpp"
#include "engine/therapy/human_input.hpp"
#include "engine/therapy/live_setting.hpp"
#include "engine/therapy/movement_schedule.hpp"
#include "engine/therapy/period_claim.hpp"
#include "engine/therapy/plan.hpp"
#include "engine/therapy/sample.hpp"
#include "engine/therapy/session_state.hpp"
#include "engine/therapy/tick_timing.hpp"
#include "engine/therapy/trial_runner.hpp"

namespace bead::engine {

enum class Pacing : std::uint8_t { realtime, fast };

struct SessionConfig {
  double control_rate_hz = 1000.0;  // up to 2500 (the HapticMaster's loop rate)
  Pacing pacing = Pacing::realtime;
  RobotConfig robot;
  PatientArmConfig arm;
  WorkspaceWallConfig wall;
  // After a stop or an e-stop the robot is disabled (braked) and telemetry goes on this long,
  // so the record shows the arm coming to rest. A completed session ends at rest already.
  double run_out_s = 0.2;
  // Pause and resume ease the plan clock to a standstill and back over this long.
  double pause_ramp_s = 0.3;
};

using SampleRing = SpscRing<Sample, 8192>;
using TrialRing = SpscRing<TrialRecord, 256>;
using EventRing = SpscRing<SessionEvent, 512>;

// One therapy session's live state. A control worker owns it: attach() runs on the worker's
// thread, and tick() on one thread at a time, the worker's or a peer's covering for it, each
// holding claim(). request() and the read accessors may be called from any thread; the
// rings have exactly one consumer (the telemetry pump).
class Session {
 public:
  // On the simulated HapticMaster (built by attach()) with the simulated patient's arm in it,
  // moved by `patient`.
  Session(SessionConfig config, MovementSchedule schedule, PatientModel patient);
  // On `device` (not null), which config.robot describes, without a simulated patient: nothing
  // pushes but the device's own patient, nothing breaks away, a fork's intended target is -1.
  Session(SessionConfig config, MovementSchedule schedule, std::unique_ptr<HapticDevice> device);
  ~Session();
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;

  // False while a fast session's sample ring is nearly full: its worker then waits for the
  // consumer rather than lose samples (fast pacing has no clock to keep).
  bool has_ring_room() const {
    return finished() || samples_->size_approx() + 64 < SampleRing::capacity();
  }

  // Builds the simulated device (unless the session was given one), enables the device and
  // reserves every buffer; on the ticking thread, before tick().
  void attach();
  bool attached() const { return attached_; }
  // One control period. Never blocks, allocates or does I/O.
  void tick();
  // Terminal and the run-out elapsed: the worker drops the session.
  bool finished() const { return finished_.load(std::memory_order_acquire); }
  // A stop or e-stop accepted and not yet honoured by a tick: its worker ticks it first.
  bool stop_pending() const {
    return is_terminal(target_.load(std::memory_order_relaxed)) &&
           !is_terminal(state_.load(std::memory_order_relaxed));
  }

  // Validates the command against the state the session is heading for and queues it for the
  // next tick. An invalid transition is an Error with code "invalid_transition".
  // `requested_at`: when the command arrived (steady_clock; default now), for the e-stop
  // latency below.
  Status request(SessionCommand command, std::chrono::steady_clock::time_point requested_at = {});
  // For a session ended by an e-stop: from the arrival of the (first accepted) e-stop to the
  // start of the tick that honoured it, the first tick without a commanded force. nullopt
  // before that tick.
  std::optional<std::chrono::nanoseconds> estop_latency() const;

  SessionState state() const { return state_.load(std::memory_order_acquire); }
  // The state the accepted requests lead to; the next tick goes there.
  SessionState target_state() const { return target_.load(std::memory_order_acquire); }
  // Session time (it runs on while paused); once terminal, the time the session ended.
  double t_s() const;
  // The session clock a therapist reads: session time less the time spent paused.
  double active_s() const;
  std::int32_t trials_completed() const {
    return trials_completed_.load(std::memory_order_relaxed);
  }
  std::uint64_t ticks() const { return ticks_.load(std::memory_order_relaxed); }
  // Realtime ticks that ended after their period (recorded by the control worker).
  std::uint64_t deadline_misses() const { return timing_.deadline_misses(); }
  // The lateness and duration of each tick, as the control worker that ran it measured them.
  // Written by the holder of claim() only (relaxed atomics); read by anyone.
  TickTiming& timing() { return timing_; }
  // Whose tick it is (realtime): see PeriodClaim.
  PeriodClaim& claim() { return claim_; }
  const TickTiming& timing() const { return timing_; }
  std::uint64_t sample_overflows() const {
    return sample_overflows_.load(std::memory_order_relaxed);
  }

  const MovementSchedule& schedule() const { return schedule_; }
  const SessionConfig& config() const { return config_; }
  double dt_s() const { return dt_s_; }

  // Frees the rings of a finished session once its consumer has drained them for the last time
  // (the session keeps its figures and state; samples() and friends must not be used after).
  void release_rings();

  // A patient screen's input (a human patient model's push): written by the screen's socket,
  // read by the tick. Input older than kHumanInputMaxAgeS, or none connected, is no push.
  HumanInput& human_input() { return human_input_; }
  // The therapist's changes of assistance and of the guidance stiffness's share of the plan's,
  // written from any thread and applied by the tick (TrialRunner::set_assistance,
  // set_stiffness_scale), each an `assistance_changed` or `stiffness_changed` event.
  LiveSetting& live_assistance() { return live_assistance_; }
  LiveSetting& live_stiffness() { return live_stiffness_; }
  bool patient_is_human() const { return patient_motor_ && patient_motor_->human(); }
  static constexpr double kHumanInputMaxAgeS = 0.1;

  SampleRing& samples() { return *samples_; }
  TrialRing& trials() { return *trials_; }
  EventRing& events() { return *events_; }

 private:
  void apply_commands();
  void enter(SessionState next);
  void advance_clock_rate();
  void push_trial(const TrialRecord& trial);
  void emit(const SessionEvent& event);
  void report_safety(unsigned flags, double requested_n, double speed, double wall_depth_m);
  void report_overflow_run();
  void apply_human_input(double now_s);

  SessionConfig config_;
  MovementSchedule schedule_;
  std::optional<PatientMotor> patient_motor_;  // the simulated patient's muscles
  TrialRunner runner_;                         // over schedule_
  double dt_s_;
  std::unique_ptr<HapticDevice> device_;
  SimulatedPatientArm* patient_arm_ = nullptr;  // the simulated device's, moved by patient_motor_
  bool attached_ = false;
  std::unique_ptr<SampleRing> samples_;
  std::unique_ptr<TrialRing> trials_;
  std::unique_ptr<EventRing> events_;

  // Tick-owned state.
  double ramp_ = 0.0;        // 0..1, linear in time
  double clock_rate_ = 0.0;  // d(plan time)/d(session time), eased from ramp_: 0 while paused
  TrajectoryPoint bead_;
  unsigned last_safety_flags_ = 0;
  std::uint64_t run_out_ticks_left_ = 0;
  std::uint64_t overflow_run_ = 0;  // samples lost since the ring was last accepting
  double overflow_run_t_s_ = 0.0;
  HumanInput::Reading human_reading_;
  std::int64_t applied_input_seq_ = -1;    // the seq of the input the last tick applied
  std::uint32_t input_connects_seen_ = 0;  // already made events
  std::uint32_t input_disconnects_seen_ = 0;

  // Shared with other threads.
  std::atomic<SessionState> state_{SessionState::created};
  std::atomic<SessionState> target_{
      SessionState::created};  // where requests lead; set in request()
  std::atomic<std::uint64_t> ticks_{0};
  std::atomic<std::uint64_t> end_ticks_{0};  // ticks_ when the terminal state was entered
  std::atomic<std::uint64_t> paused_ticks_{0};
  std::atomic<std::int32_t> trials_completed_{0};
  TickTiming timing_;
  PeriodClaim claim_;
  std::atomic<std::uint64_t> sample_overflows_{0};
  std::atomic<bool> finished_{false};
  // steady_clock ns since its epoch; 0: not yet.
  std::atomic<std::int64_t> estop_requested_ns_{0};
  std::atomic<std::int64_t> estop_honoured_ns_{0};
  std::mutex request_mutex_;  // serialises request() callers; never taken by tick()
  HumanInput human_input_;
  LiveSetting live_assistance_;
  std::uint64_t live_assistance_seen_ = 0;
  LiveSetting live_stiffness_;
  std::uint64_t live_stiffness_seen_ = 0;
};

}  // namespace bead::engine
