// Nanoseconds per 3D trajectory sample (position, velocity, acceleration and jerk) for every
// kind, beside a naive baseline in the same run: the tau7 form of minimum jerk evaluated with
// std::pow per term and its coefficients (Amirabdollahian eqs 4-9, 11) recomputed per sample.
// Also the cost of building trajectories and a whole session's movement schedule.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "engine/therapy/movement_schedule.hpp"
#include "engine/trajectory/trajectory.hpp"
#include "server/json/plan_json.hpp"

namespace bead::engine {
namespace {

// Each iteration evaluates a batch of sample times spread over the movement (and a little
// beyond both ends), so that no work carries from one sample to the next.
constexpr int kBatch = 1000;

std::vector<double> sample_times(double duration_s) {
  std::vector<double> t;
  for (int i = 0; i < kBatch; ++i) t.push_back(-0.05 + (duration_s + 0.1) * i / (kBatch - 1));
  return t;
}

Eigen::Vector3d a_point() {
  return {0.42, -0.08, 0.02};
}
Eigen::Vector3d b_point() {
  return {0.58, 0.11, -0.04};
}
Eigen::Vector3d c_point() {
  return {0.50, 0.20, 0.05};
}

TrajectorySpec movement(TrajectoryKind kind) {
  TrajectorySpec s;
  s.kind = kind;
  s.from.p = a_point();
  s.to.p = b_point();
  s.duration_s = 1.5;
  s.height_m = 0.08;
  s.mid_velocity_ratio = 0.8;
  if (kind == TrajectoryKind::quintic) {
    s.from.v = {0.05, 0.02, 0.0};
    s.to.a = {0.0, -0.1, 0.3};
  }
  return s;
}

TrajectorySpec target_switch() {
  TrajectorySpec s;
  s.kind = TrajectoryKind::superposition;
  TrajectorySpec first = movement(TrajectoryKind::min_jerk);
  TrajectorySpec second = first;
  second.from.p = b_point();
  second.to.p = c_point();
  second.start_s = 0.6;
  s.components = {first, second};
  return s;
}

void per_sample(benchmark::State& state) {
  state.SetItemsProcessed(state.iterations() * kBatch);
  state.counters["ns_per_sample"] =
      benchmark::Counter(static_cast<double>(state.iterations() * kBatch),
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

void sample(benchmark::State& state, const Trajectory& trajectory) {
  const std::vector<double> times = sample_times(trajectory.duration_s());
  for (auto _ : state) {
    for (double t : times) benchmark::DoNotOptimize(trajectory.at(t));
  }
  state.SetItemsProcessed(state.iterations() * kBatch);
  state.counters["ns_per_sample"] =
      benchmark::Counter(static_cast<double>(state.iterations() * kBatch),
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

void BM_Sample(benchmark::State& state, TrajectorySpec spec) {
  sample(state, Trajectory::build(spec).value());
}

void BM_SampleQuadraticMinJerk(benchmark::State& state) {
  TrajectorySpec s = movement(TrajectoryKind::min_jerk);
  s.time_map = {TimeMapKind::quadratic, 1.0};
  sample(state, Trajectory::build(s).value());
}

// The baseline: what a first implementation of the papers' formulas would do per sample.
TrajectoryPoint naive_min_jerk(const Eigen::Vector3d& from, const Eigen::Vector3d& to, double d,
                               double t) {
  TrajectoryPoint p;
  if (t <= 0.0 || t >= d) {
    p.position = t <= 0.0 ? from : to;
    return p;
  }
  const double tau = 1.0 + (2.0 / d) * (t - d);  // eq 23
  const double rate = 2.0 / d;
  for (int axis = 0; axis < 3; ++axis) {
    const double delta = to[axis] - from[axis];      // eq 9
    const double a = (from[axis] + to[axis]) / 2.0;  // eq 4
    const double b = 15.0 / 16.0 * delta;            // eq 11
    const double c[8] = {a,   b,
                         0.0, 35.0 / 16.0 * delta - 3.0 * b,  // eq 6
                         0.0, 3.0 * b - 21.0 / 8.0 * delta,   // eq 7
                         0.0, 15.0 / 16.0 * delta - b};       // eq 8
    double x = 0, v = 0, acc = 0, j = 0;
    for (int k = 0; k < 8; ++k) {
      x += c[k] * std::pow(tau, k);
      if (k >= 1) v += k * c[k] * std::pow(tau, k - 1);
      if (k >= 2) acc += k * (k - 1) * c[k] * std::pow(tau, k - 2);
      if (k >= 3) j += k * (k - 1) * (k - 2) * c[k] * std::pow(tau, k - 3);
    }
    p.position[axis] = x;
    p.velocity[axis] = v * rate;
    p.acceleration[axis] = acc * rate * rate;
    p.jerk[axis] = j * rate * rate * rate;
  }
  return p;
}

void BM_NaiveMinJerkBaseline(benchmark::State& state) {
  const std::vector<double> times = sample_times(1.5);
  for (auto _ : state) {
    for (double t : times) benchmark::DoNotOptimize(naive_min_jerk(a_point(), b_point(), 1.5, t));
  }
  state.SetItemsProcessed(state.iterations() * kBatch);
  state.counters["ns_per_sample"] =
      benchmark::Counter(static_cast<double>(state.iterations() * kBatch),
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

// The floor: Fligge eq 3 and its derivatives written out by hand for one fixed movement, no
// rests, no map, no dispatch: what the arithmetic itself costs.
TrajectoryPoint hand_written_min_jerk(const Eigen::Vector3d& from, const Eigen::Vector3d& to,
                                      double inverse_d, double t) {
  const double e = t * inverse_d;
  const double u = 1.0 - e;
  const double s = e * e * e * (10.0 + e * (-15.0 + 6.0 * e));
  const Eigen::Vector3d delta = to - from;
  return {from + s * delta, (30.0 * e * e * u * u * inverse_d) * delta,
          (60.0 * e * u * (1.0 - 2.0 * e) * inverse_d * inverse_d) * delta,
          (60.0 * (1.0 - 6.0 * e * u) * inverse_d * inverse_d * inverse_d) * delta};
}

void BM_HandWrittenMinJerkFloor(benchmark::State& state) {
  std::vector<double> times = sample_times(1.5);
  for (double& t : times) t = std::clamp(t, 0.0, 1.5);
  for (auto _ : state) {
    for (double t : times)
      benchmark::DoNotOptimize(hand_written_min_jerk(a_point(), b_point(), 1.0 / 1.5, t));
  }
  per_sample(state);
}

void BM_Build(benchmark::State& state, TrajectorySpec spec) {
  for (auto _ : state) benchmark::DoNotOptimize(Trajectory::build(spec));
}

void BM_BuildDemoSchedule(benchmark::State& state) {
  const auto plan = server::plan_from_json(server::demo_plan_json(), "plan", RobotConfig{}).value();
  for (auto _ : state) benchmark::DoNotOptimize(MovementSchedule::from_plan(plan));
  state.counters["movements"] =
      static_cast<double>(MovementSchedule::from_plan(plan).movements.size());
}

BENCHMARK(BM_NaiveMinJerkBaseline);
BENCHMARK(BM_HandWrittenMinJerkFloor);
BENCHMARK_CAPTURE(BM_Sample, min_jerk, movement(TrajectoryKind::min_jerk));
BENCHMARK(BM_SampleQuadraticMinJerk);
BENCHMARK_CAPTURE(BM_Sample, tau7, movement(TrajectoryKind::tau7));
BENCHMARK_CAPTURE(BM_Sample, quintic, movement(TrajectoryKind::quintic));
BENCHMARK_CAPTURE(BM_Sample, up_and_over, movement(TrajectoryKind::up_and_over));
BENCHMARK_CAPTURE(BM_Sample, target_switch, target_switch());
BENCHMARK_CAPTURE(BM_Build, min_jerk, movement(TrajectoryKind::min_jerk));
BENCHMARK_CAPTURE(BM_Build, quintic, movement(TrajectoryKind::quintic));
BENCHMARK_CAPTURE(BM_Build, target_switch, target_switch());
BENCHMARK(BM_BuildDemoSchedule);

}  // namespace
}  // namespace bead::engine

BENCHMARK_MAIN();
