// One realtime session at 1 kHz for a given wall time (default 60 s) on the realtime control
// worker, exactly as `bead serve` runs it (without the server): counts deadline misses and
// reports tick lateness. Run: build/tests/bench/realtime_session_bench [seconds]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <thread>
#include <vector>

#include "engine/therapy/session_runner.hpp"

using namespace bead::engine;

int main(int argc, char** argv) {
  const double seconds = argc > 1 ? std::atof(argv[1]) : 60.0;
  Exercise e;
  e.targets = {Eigen::Vector3d(0.12, 0, 0), Eigen::Vector3d(0, 0.1, 0.05)};
  e.return_to_start = true;
  e.duration_s = 1.5;
  e.repetitions = 1000;
  SessionConfig config;
  config.pacing = Pacing::realtime;
  auto session =
      std::make_shared<Session>(config, MovementSchedule::from_plan(Plan{{e}}), PatientModel{});
  (void)session->request(SessionCommand::start);
  SessionRunner runner(SessionRunnerConfig{1, 1000.0});
  runner.run(session);

  // Drain like the telemetry pump and measure the lag of each sample behind wall time.
  const auto start = std::chrono::steady_clock::now();
  std::vector<double> lag_ms;
  lag_ms.reserve(static_cast<std::size_t>(seconds * 1000) + 1000);
  Sample sample;
  TrialRecord trial;
  SessionEvent event;
  bool started = false;
  std::chrono::steady_clock::time_point t0;
  while (std::chrono::steady_clock::now() - start < std::chrono::duration<double>(seconds)) {
    while (session->samples().pop(sample)) {
      const auto now = std::chrono::steady_clock::now();
      if (!started) {
        t0 = now - std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                       std::chrono::duration<double>(sample.t_s));
        started = true;
      }
      const double expected = sample.t_s;
      const double actual = std::chrono::duration<double>(now - t0).count();
      lag_ms.push_back(1e3 * (actual - expected));
    }
    while (session->trials().pop(trial)) {
    }
    while (session->events().pop(event)) {
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  const auto ticks = static_cast<double>(session->ticks());
  const auto misses = static_cast<double>(session->deadline_misses());
  (void)session->request(SessionCommand::stop);
  std::sort(lag_ms.begin(), lag_ms.end());
  auto pct = [&](double p) {
    return lag_ms.empty()
               ? 0.0
               : lag_ms[static_cast<std::size_t>(p * static_cast<double>(lag_ms.size() - 1))];
  };
  std::printf(
      "realtime session: %.0f s wall, %.0f ticks (%.1f%% of 1 kHz), %.0f deadline misses "
      "(%.4f%%)\n",
      seconds, ticks, 100.0 * ticks / (seconds * 1000.0), misses,
      100.0 * misses / std::max(1.0, ticks));
  std::printf(
      "sample delivery lag vs wall clock (ms, includes the 5 ms drain period): p50 %.3f "
      "p99 %.3f max %.3f\n",
      pct(0.5), pct(0.99), lag_ms.empty() ? 0.0 : lag_ms.back());
  return 0;
}
