#include "engine/trajectory/trajectory_segment.hpp"

#include <gtest/gtest.h>

#include "closed_forms.hpp"

namespace bead::engine {
namespace {

namespace cf = closed_form;

const Eigen::Vector3d kFrom(0.05, -0.12, 0.2);
const Eigen::Vector3d kTo(-0.1, 0.08, 0.25);

TrajectorySegment segment(TrajectorySegment::Shape shape, double duration_s) {
  TrajectorySegment s;
  s.shape = shape;
  s.duration_s = duration_s;
  s.time_map = TimeMap(TimeMapSpec{}, duration_s);
  s.from = kFrom;
  s.to = kTo;
  return s;
}

// Some tau states a caller might supply, with all three rates non-zero.
std::vector<TauState> tau_states() {
  std::vector<TauState> out;
  for (int i = 0; i <= 20; ++i) {
    TauState s;
    s.tau = -1.0 + 2.0 * i / 20.0;
    s.rate = 0.3 + 0.05 * i;
    s.rate2 = -0.4 + 0.07 * i;
    s.rate3 = 0.9 - 0.1 * i;
    out.push_back(s);
  }
  return out;
}

cf::Map as_map(const TauState& s) {
  return {s.tau, s.rate, s.rate2, s.rate3};
}

TEST(TrajectorySegment, MinJerkAtTauIsTheChainRuleOfFliggeEquation3) {
  const TrajectorySegment s = segment(TrajectorySegment::Shape::min_jerk, 1.0);
  for (const TauState& tau : tau_states()) {
    EXPECT_TRUE(cf::same_point(s.at_tau(tau), cf::min_jerk_mapped(kFrom, kTo, as_map(tau)), 1e-12))
        << "tau " << tau.tau;
  }
}

TEST(TrajectorySegment, Tau7AtTauIsTheChainRuleOfEquation3) {
  TrajectorySegment s = segment(TrajectorySegment::Shape::tau7, 1.0);
  for (double r : {0.0, 0.7, 1.05}) {
    s.tau7 = OddTau7(r);
    for (const TauState& tau : tau_states()) {
      EXPECT_TRUE(cf::same_point(s.at_tau(tau), cf::tau7_mapped(kFrom, kTo, r, as_map(tau)), 1e-12))
          << "r " << r << " tau " << tau.tau;
    }
  }
}

TEST(TrajectorySegment, UpAndOverAtTauAddsTheLiftOnZ) {
  TrajectorySegment s = segment(TrajectorySegment::Shape::up_and_over, 1.0);
  s.tau7 = OddTau7(0.8);
  s.height_m = 0.07;
  for (const TauState& tau : tau_states()) {
    EXPECT_TRUE(cf::same_point(s.at_tau(tau),
                               cf::up_and_over_mapped(kFrom, kTo, 0.8, 0.07, as_map(tau)), 1e-12))
        << "tau " << tau.tau;
  }
}

TEST(TrajectorySegment, QuinticAtTauRunsInRescaledTime) {
  // The quintic lives in t' = (tau + 1) d / 2: its tau derivatives are its t' derivatives times
  // (d / 2)^n, then through the caller's rates.
  const double d = 1.6;
  BoundaryState from;
  from.p = kFrom;
  from.v = Eigen::Vector3d(0.1, 0.0, -0.2);
  from.a = Eigen::Vector3d(0.5, 1.0, 0.0);
  BoundaryState to;
  to.p = kTo;
  to.v = Eigen::Vector3d(0.0, 0.3, 0.1);
  to.a = Eigen::Vector3d(-0.2, 0.0, 0.4);
  TrajectorySegment s = segment(TrajectorySegment::Shape::quintic, d);
  s.quintic = Quintic(from, to, d);
  for (const TauState& tau : tau_states()) {
    const TrajectoryPoint q = s.quintic.at((tau.tau + 1.0) * d / 2.0);
    const double k = d / 2.0;
    TrajectoryPoint expected;
    expected.position = q.position;
    for (int axis = 0; axis < 3; ++axis) {
      const cf::Scalar in_tau{q.position[axis], q.velocity[axis] * k, q.acceleration[axis] * k * k,
                              q.jerk[axis] * k * k * k};
      const cf::Scalar in_t = cf::compose(in_tau, as_map(tau));
      expected.velocity[axis] = in_t.v1;
      expected.acceleration[axis] = in_t.v2;
      expected.jerk[axis] = in_t.v3;
    }
    EXPECT_TRUE(cf::same_point(s.at_tau(tau), expected, 1e-12)) << "tau " << tau.tau;
  }
  // Under its own linear map the segment is the quintic in plain time.
  for (int i = 0; i <= 50; ++i) {
    const double t = d * i / 50.0;
    EXPECT_TRUE(cf::same_point(s.at_local(t), s.quintic.at(t), 1e-12)) << "t " << t;
  }
}

TEST(TrajectorySegment, AtLocalGoesThroughItsTimeMap) {
  TrajectorySegment s = segment(TrajectorySegment::Shape::min_jerk, 2.0);
  TimeMapSpec quadratic;
  quadratic.kind = TimeMapKind::quadratic;
  quadratic.b_per_s = 0.3;
  s.time_map = TimeMap(quadratic, 2.0);
  for (int i = -5; i <= 105; ++i) {
    const double t = 2.0 * i / 100.0;
    EXPECT_TRUE(cf::same_point(
        s.at_local(t), cf::min_jerk_mapped(kFrom, kTo, cf::quadratic_map(2.0, 0.3, t)), 1e-12))
        << "t " << t;
  }
}

}  // namespace
}  // namespace bead::engine
