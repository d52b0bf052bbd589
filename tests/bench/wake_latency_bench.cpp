// The platform's baseline for realtime pacing: a bare loop sleeping to absolute 1 ms deadlines
// on steady_clock, with the same timer slack and SCHED_FIFO priority as a realtime control
// worker, and no work at all. Its late wake-ups bound what any control loop here can achieve.
// Run: build/tests/bench/wake_latency_bench [seconds]
#include <pthread.h>
#include <sched.h>
#include <sys/prctl.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <thread>
#include <vector>

int main(int argc, char** argv) {
  const double seconds = argc > 1 ? std::atof(argv[1]) : 20.0;
  prctl(PR_SET_TIMERSLACK, 1UL, 0UL, 0UL, 0UL);
  sched_param param{};
  param.sched_priority = 50;
  const bool fifo = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param) == 0;
  using clock = std::chrono::steady_clock;
  const auto n = static_cast<std::size_t>(seconds * 1000.0);
  std::vector<double> late_us;
  late_us.reserve(n);
  auto deadline = clock::now();
  for (std::size_t i = 0; i < n; ++i) {
    deadline += std::chrono::milliseconds(1);
    std::this_thread::sleep_until(deadline);
    late_us.push_back(std::chrono::duration<double, std::micro>(clock::now() - deadline).count());
  }
  const auto over =
      std::count_if(late_us.begin(), late_us.end(), [](double l) { return l > 1000.0; });
  std::sort(late_us.begin(), late_us.end());
  auto pct = [&](double p) {
    return late_us[static_cast<std::size_t>(p * static_cast<double>(n - 1))];
  };
  std::printf(
      "wake-up lateness at 1 kHz (%s): p50 %.1f us, p99 %.1f us, p99.9 %.1f us, max %.1f us; "
      "later than one period: %ld of %zu (%.3f%%)\n",
      fifo ? "SCHED_FIFO" : "normal priority", pct(0.5), pct(0.99), pct(0.999), late_us.back(),
      static_cast<long>(over), n, 100.0 * static_cast<double>(over) / static_cast<double>(n));
  return 0;
}
