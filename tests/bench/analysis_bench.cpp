// Cost of analysing one trial (issue 6): a 10 s trial at 1 kHz, every metric of
// engine/analysis (speed, onset/offset, peaks, PMV, path length, deviation from the planned
// path, minimum-jerk fit, SPARC, LDLJ), beside the baseline of computing the speed alone.
// Run: build/tests/bench/analysis_bench
#include <benchmark/benchmark.h>

#include "engine/analysis/movement_metrics.hpp"

namespace {

using namespace bead::engine;

// A reach of 10 s at 1 kHz: two overlapping minimum-jerk sub-movements, with 1 s of rest.
SampledPath ten_second_trial() {
  const Trajectory first = Trajectory::min_jerk(Eigen::Vector3d::Zero(), {0.12, 0, 0}, 5.0);
  const Trajectory second = Trajectory::min_jerk(Eigen::Vector3d::Zero(), {0, 0.08, 0.02}, 4.0);
  SampledPath path;
  path.dt_s = 0.001;
  for (int k = 0; k < 10'000; ++k) {
    const double t = k * 0.001;
    path.positions.push_back(first.at(t - 0.5).position + second.at(t - 4.5).position);
  }
  return path;
}

void BM_AnalyzeTrial(benchmark::State& state) {
  const SampledPath path = ten_second_trial();
  const Trajectory planned = Trajectory::min_jerk(Eigen::Vector3d::Zero(), {0.12, 0.08, 0.02}, 8.0);
  MovementContext context;
  context.planned = &planned;
  context.target = planned.end();
  for (auto _ : state) benchmark::DoNotOptimize(analyze_movement(path, context));
}
BENCHMARK(BM_AnalyzeTrial)->Unit(benchmark::kMicrosecond)->MinTime(1.0);

// Baseline: the central-difference speed of the same samples, the least any analysis does.
void BM_SpeedOnly(benchmark::State& state) {
  const SampledPath path = ten_second_trial();
  for (auto _ : state) benchmark::DoNotOptimize(norms(velocities(path)));
}
BENCHMARK(BM_SpeedOnly)->Unit(benchmark::kMicrosecond)->MinTime(1.0);

}  // namespace

BENCHMARK_MAIN();
