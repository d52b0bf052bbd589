// Cost of one control tick of a passive session with a limp patient (device read, bead,
// spring-damper, safety limits, ODE step of robot + arm, sample into the ring), fast pacing.
// Run: build/tests/bench/tick_bench
#include <benchmark/benchmark.h>

#include "engine/sim/simulated_haptic_master.hpp"
#include "engine/therapy/session.hpp"

namespace {

using namespace bead::engine;

Plan demo_plan() {
  Exercise e;
  e.targets = {Eigen::Vector3d(0.12, 0, 0), Eigen::Vector3d(0, 0.1, 0.05)};
  e.return_to_start = true;
  e.duration_s = 1.5;
  e.repetitions = 200;  // long enough never to complete inside the benchmark
  return Plan{{e}};
}

// The active mode's tick: the bead is the path point nearest the hand (58 path evaluations),
// the corridor force, and a patient that moves by itself; forks selected by force in between.
Plan active_plan() {
  Exercise reach;
  reach.mode = TherapyMode::active;
  reach.time_map.kind = TimeMapKind::progress;
  reach.targets = {Eigen::Vector3d(0.12, 0, 0), Eigen::Vector3d(0, 0.1, 0.05)};
  reach.return_to_start = true;
  reach.duration_s = 1.5;
  reach.repetitions = 200;
  return Plan{{reach}};
}

void run_ticks(benchmark::State& state, const Plan& plan, const PatientModel& patient) {
  SessionConfig config;
  config.pacing = Pacing::fast;
  Session session(config, MovementSchedule::from_plan(plan), patient);
  session.attach();
  (void)session.request(SessionCommand::start);
  Sample sample;
  TrialRecord trial;
  SessionEvent event;
  for (auto _ : state) {
    session.tick();
    // The pump's share is not part of the tick; keep the rings from filling.
    while (session.samples().pop(sample)) {
    }
    while (session.trials().pop(trial)) {
    }
    while (session.events().pop(event)) {
    }
  }
  state.counters["sim_s_per_wall_s"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * session.dt_s(), benchmark::Counter::kIsRate);
}

void BM_SessionTick(benchmark::State& state) {
  PatientModel limp;
  limp.seed = 7;
  run_ticks(state, demo_plan(), limp);
}
BENCHMARK(BM_SessionTick)->Unit(benchmark::kMicrosecond)->MinTime(2.0);

void BM_ActiveSessionTick(benchmark::State& state) {
  PatientModel healthy;
  healthy.strength = 1.0;
  healthy.seed = 7;
  run_ticks(state, active_plan(), healthy);
}
BENCHMARK(BM_ActiveSessionTick)->Unit(benchmark::kMicrosecond)->MinTime(2.0);

// Baseline: the simulated device alone (ODE world of robot and limp arm, one dWorldStep) with no
// commanded force, resting at the workspace centre; the tick's cost above this is Bead's own.
void BM_DeviceStep(benchmark::State& state) {
  ode_thread_init();
  SimulatedHapticMaster device(RobotConfig{}, PatientArmConfig{}, Eigen::Vector3d::Zero());
  device.set_enabled(true);
  for (auto _ : state) {
    device.command_force(Eigen::Vector3d::Zero());
    device.step(0.001);
    benchmark::DoNotOptimize(device.read());
  }
}
BENCHMARK(BM_DeviceStep)->Unit(benchmark::kMicrosecond)->MinTime(2.0);

// Baseline of issue 4: a bare dWorldStep of the same world (robot, limp arm, their joints).
void BM_BareWorldStep(benchmark::State& state) {
  ode_thread_init();
  SimulatedHapticMaster device(RobotConfig{}, PatientArmConfig{}, Eigen::Vector3d::Zero());
  device.set_enabled(true);
  for (auto _ : state) device.world_step_only(0.001);
}
BENCHMARK(BM_BareWorldStep)->Unit(benchmark::kMicrosecond)->MinTime(2.0);

}  // namespace

BENCHMARK_MAIN();
