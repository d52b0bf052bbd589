#include "engine/trajectory/trajectory.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <random>
#include <string>

#include "allocation_counter.hpp"
#include "closed_forms.hpp"
#include "spec_builders.hpp"

namespace bead::engine {
namespace {

namespace cf = closed_form;

const Eigen::Vector3d kA(0.05, -0.1, 0.02);
const Eigen::Vector3d kB(-0.12, 0.15, 0.1);
const Eigen::Vector3d kC(0.2, 0.1, -0.05);

using spec_builders::movement;

TrajectorySpec tau7(const Eigen::Vector3d& from, const Eigen::Vector3d& to, double duration_s,
                    double r) {
  TrajectorySpec s = movement(TrajectoryKind::tau7, from, to, duration_s);
  s.mid_velocity_ratio = r;
  return s;
}

TrajectorySpec up_and_over(const Eigen::Vector3d& from, const Eigen::Vector3d& to,
                           double duration_s, double height_m, double r = 15.0 / 16.0) {
  TrajectorySpec s = movement(TrajectoryKind::up_and_over, from, to, duration_s);
  s.height_m = height_m;
  s.mid_velocity_ratio = r;
  return s;
}

TrajectorySpec with_map(TrajectorySpec s, TimeMapKind kind, double b_per_s = 0.0) {
  s.time_map.kind = kind;
  s.time_map.b_per_s = b_per_s;
  return s;
}

TrajectorySpec superposition(std::vector<TrajectorySpec> components) {
  TrajectorySpec s;
  s.kind = TrajectoryKind::superposition;
  s.components = std::move(components);
  return s;
}

Trajectory build(const TrajectorySpec& spec) {
  auto r = Trajectory::build(spec);
  EXPECT_TRUE(r.ok()) << r.error().message;
  return r.ok() ? *r : Trajectory();
}

Error rejection(const TrajectorySpec& spec) {
  auto r = Trajectory::build(spec);
  EXPECT_FALSE(r.ok()) << "accepted";
  return r.ok() ? Error{} : r.error();
}

// ---- The test's own evaluation of a spec, from the closed forms of the papers. ----

cf::Map map_of(const TrajectorySpec& s, double t) {
  if (s.time_map.kind == TimeMapKind::quadratic)
    return cf::quadratic_map(s.duration_s, s.time_map.b_per_s, t);
  return cf::linear_map(s.duration_s, t);  // linear, and progress at its nominal pace
}

// One movement at time t since its own start.
TrajectoryPoint expected_movement(const TrajectorySpec& s, double t) {
  const cf::Map m = map_of(s, t);
  switch (s.kind) {
    case TrajectoryKind::min_jerk:
      return cf::min_jerk_mapped(s.from.p, s.to.p, m);
    case TrajectoryKind::tau7:
      return cf::tau7_mapped(s.from.p, s.to.p, s.mid_velocity_ratio, m);
    case TrajectoryKind::up_and_over:
      return cf::up_and_over_mapped(s.from.p, s.to.p, s.mid_velocity_ratio, s.height_m, m);
    case TrajectoryKind::quintic: {
      if (s.from.at_rest() && s.to.at_rest()) return cf::min_jerk_mapped(s.from.p, s.to.p, m);
      // Moving ends: linear map only; Fligge eq 5 with eq 6 (checked in quintic_test).
      TrajectoryPoint p;
      if (t < 0.0) {
        p.position = s.from.p;
      } else if (t > s.duration_s) {
        p.position = s.to.p;
      } else {
        p = Quintic(s.from, s.to, s.duration_s).at(t);
      }
      return p;
    }
    case TrajectoryKind::superposition:
      break;
  }
  ADD_FAILURE() << "not a movement";
  return {};
}

struct Leaf {
  const TrajectorySpec* spec;
  double start_s;
};

void leaves(const TrajectorySpec& s, double offset, std::vector<Leaf>& out) {
  if (s.kind != TrajectoryKind::superposition) {
    out.push_back({&s, offset});
    return;
  }
  for (const auto& c : s.components) leaves(c, offset + c.start_s, out);
}

// Amirabdollahian eq 18 generalised: the first movement absolute, every later one adding its
// displacement from its own start point (zero before its start, constant after its end).
TrajectoryPoint expected(const TrajectorySpec& spec, double t) {
  std::vector<Leaf> all;
  leaves(spec, 0.0, all);
  TrajectoryPoint sum = expected_movement(*all[0].spec, t - all[0].start_s);
  for (std::size_t i = 1; i < all.size(); ++i) {
    const TrajectoryPoint q = expected_movement(*all[i].spec, t - all[i].start_s);
    sum.position += q.position - all[i].spec->from.p;
    sum.velocity += q.velocity;
    sum.acceleration += q.acceleration;
    sum.jerk += q.jerk;
  }
  return sum;
}

TrajectoryPoint at_rest(const Eigen::Vector3d& p) {
  TrajectoryPoint q;
  q.position = p;
  return q;
}

// Position, velocity and acceleration (not jerk) within tol.
::testing::AssertionResult same_state(const TrajectoryPoint& actual,
                                      const TrajectoryPoint& expected_point, double tol) {
  if (auto r = cf::near(actual.position, expected_point.position, tol); !r)
    return ::testing::AssertionFailure() << "position: " << r.message();
  if (auto r = cf::near(actual.velocity, expected_point.velocity, tol); !r)
    return ::testing::AssertionFailure() << "velocity: " << r.message();
  if (auto r = cf::near(actual.acceleration, expected_point.acceleration, tol); !r)
    return ::testing::AssertionFailure() << "acceleration: " << r.message();
  return ::testing::AssertionSuccess();
}

std::vector<double> times(double d, int n, double margin = 0.0) {
  std::vector<double> out;
  for (int i = 0; i <= n; ++i) out.push_back(-margin + (d + 2.0 * margin) * i / n);
  return out;
}

double simpson_jerk_cost(const Trajectory& traj, std::vector<double> cuts, int n) {
  return cf::simpson([&traj](double t) { return traj.at(t).jerk.squaredNorm(); }, std::move(cuts),
                     n);
}

double polyline_length(const Trajectory& traj, int n) {
  double length = 0.0;
  Eigen::Vector3d previous = traj.at(0.0).position;
  for (int i = 1; i <= n; ++i) {
    const Eigen::Vector3d p = traj.at(traj.duration_s() * i / n).position;
    length += (p - previous).norm();
    previous = p;
  }
  return length;
}

// ---- The default trajectory. ----

TEST(Trajectory, DefaultRestsAtTheOrigin) {
  const Trajectory traj;
  EXPECT_EQ(traj.duration_s(), 0.0);
  EXPECT_EQ(traj.start(), Eigen::Vector3d::Zero());
  EXPECT_EQ(traj.end(), Eigen::Vector3d::Zero());
  for (double t : {-1.0, 0.0, 1.0})
    EXPECT_TRUE(cf::same_point(traj.at(t), at_rest({0, 0, 0}), 0.0));
  EXPECT_EQ(traj.jerk_cost(), 0.0);
  EXPECT_EQ(traj.path_length_m(), 0.0);
  EXPECT_FALSE(traj.progress_driven());
}

// ---- Boundary states of every kind. ----

TEST(Trajectory, EveryKindMeetsItsBoundaryStatesExactly) {
  BoundaryState qf;
  qf.p = kA;
  qf.v = Eigen::Vector3d(0.2, -0.1, 0.05);
  qf.a = Eigen::Vector3d(-0.5, 0.3, 1.0);
  BoundaryState qt;
  qt.p = kB;
  qt.v = Eigen::Vector3d(-0.1, 0.0, 0.3);
  qt.a = Eigen::Vector3d(0.2, 0.7, -0.4);
  TrajectorySpec quintic = movement(TrajectoryKind::quintic, kA, kB, 1.3);
  quintic.from = qf;
  quintic.to = qt;

  struct Case {
    std::string name;
    TrajectorySpec spec;
    TrajectoryPoint start;
    TrajectoryPoint end;
  };
  TrajectoryPoint quintic_start = at_rest(kA);
  quintic_start.velocity = qf.v;
  quintic_start.acceleration = qf.a;
  TrajectoryPoint quintic_end = at_rest(kB);
  quintic_end.velocity = qt.v;
  quintic_end.acceleration = qt.a;
  const std::vector<Case> cases = {
      {"min_jerk", movement(TrajectoryKind::min_jerk, kA, kB, 0.8), at_rest(kA), at_rest(kB)},
      {"tau7 0", tau7(kA, kB, 1.1, 0.0), at_rest(kA), at_rest(kB)},
      {"tau7 0.7", tau7(kA, kB, 1.1, 0.7), at_rest(kA), at_rest(kB)},
      {"tau7 35/32", tau7(kA, kB, 1.1, 35.0 / 32.0), at_rest(kA), at_rest(kB)},
      {"up_and_over", up_and_over(kA, kB, 2.0, 0.08, 0.9), at_rest(kA), at_rest(kB)},
      {"quintic", quintic, quintic_start, quintic_end},
      {"quintic at rest", movement(TrajectoryKind::quintic, kA, kB, 0.5), at_rest(kA), at_rest(kB)},
      {"min_jerk quadratic",
       with_map(movement(TrajectoryKind::min_jerk, kA, kB, 2.0), TimeMapKind::quadratic, 1.5),
       at_rest(kA), at_rest(kB)},
      {"tau7 progress", with_map(tau7(kA, kB, 1.0, 0.6), TimeMapKind::progress), at_rest(kA),
       at_rest(kB)},
      {"superposition",
       superposition({movement(TrajectoryKind::min_jerk, kA, kB, 1.0),
                      movement(TrajectoryKind::min_jerk, kB, kC, 0.9, 0.4)}),
       at_rest(kA), at_rest(kA + (kB - kA) + (kC - kB))},
  };
  for (const Case& c : cases) {
    const Trajectory traj = build(c.spec);
    EXPECT_TRUE(same_state(traj.at(0.0), c.start, 1e-12)) << c.name << " start";
    EXPECT_TRUE(same_state(traj.at(traj.duration_s()), c.end, 1e-12)) << c.name << " end";
    EXPECT_TRUE(cf::near(traj.start(), c.start.position, 1e-12)) << c.name;
    EXPECT_TRUE(cf::near(traj.end(), c.end.position, 1e-12)) << c.name;
  }
}

// ---- Minimum jerk (Fligge eq 3). ----

TEST(MinJerkTrajectory, IsFliggeEquation3) {
  for (double T : {0.3, 1.0, 3.7}) {
    const Trajectory traj = Trajectory::min_jerk(kA, kB, T);
    EXPECT_EQ(traj.duration_s(), T);
    for (double t : times(T, 200)) {
      EXPECT_TRUE(cf::same_point(traj.at(t), cf::min_jerk(kA, kB, T, t), 1e-12))
          << "T " << T << " t " << t;
      EXPECT_TRUE(cf::near(traj.at(t).position, cf::fligge_eq3_position(kA, kB, T, t), 1e-12));
    }
  }
}

TEST(MinJerkTrajectory, SpecOfKindMinJerkEqualsTheShortcut) {
  const Trajectory built = build(movement(TrajectoryKind::min_jerk, kA, kC, 1.4));
  const Trajectory direct = Trajectory::min_jerk(kA, kC, 1.4);
  for (double t : times(1.4, 100, 0.2)) {
    EXPECT_TRUE(cf::same_point(built.at(t), direct.at(t), 0.0)) << t;
  }
}

TEST(MinJerkTrajectory, PeakSpeedIs1875DOverTAtTheMiddle) {
  for (double T : {0.5, 1.0, 2.0}) {
    const Trajectory traj = Trajectory::min_jerk(kA, kB, T);
    const double D = (kB - kA).norm();
    const int n = 100000;
    double peak = 0.0;
    double peak_t = -1.0;
    for (int i = 0; i <= n; ++i) {
      const double t = T * i / n;
      const double speed = traj.at(t).velocity.norm();
      if (speed > peak) {
        peak = speed;
        peak_t = t;
      }
    }
    EXPECT_NEAR(peak, 1.875 * D / T, 1e-12 * D / T) << T;
    EXPECT_NEAR(peak_t, T / 2.0, T / n) << T;
    EXPECT_TRUE(cf::near(traj.at(T / 2.0).velocity.norm(), 1.875 * D / T, 1e-12));
  }
}

TEST(MinJerkTrajectory, JerkCostIs720DSquaredOverTToTheFifth) {
  for (double T : {0.3, 1.0, 2.5, 6.0}) {
    for (const Eigen::Vector3d& to : {kB, kC}) {
      const double D = (to - kA).norm();
      const double exact = 720.0 * D * D / std::pow(T, 5);
      EXPECT_NEAR(Trajectory::min_jerk(kA, to, T).jerk_cost(), exact, 1e-12 * exact) << T;
    }
  }
}

TEST(MinJerkTrajectory, HalfwayAtTheMiddleOnAStraightLine) {
  const double T = 1.7;
  const Trajectory traj = Trajectory::min_jerk(kA, kC, T);
  EXPECT_TRUE(cf::near(traj.at(T / 2.0).position, 0.5 * (kA + kC), 1e-12));
  const Eigen::Vector3d D = kC - kA;
  double previous = -1.0;
  for (double t : times(T, 500)) {
    const Eigen::Vector3d off = traj.at(t).position - kA;
    EXPECT_LT(off.cross(D).norm() / D.norm(), 1e-12) << t;
    EXPECT_LT(traj.at(t).velocity.cross(D).norm(), 1e-12) << t;
    const double progress = off.dot(D) / D.squaredNorm();
    EXPECT_GE(progress, previous) << t;
    previous = progress;
  }
  EXPECT_DOUBLE_EQ(previous, 1.0);
}

TEST(MinJerkTrajectory, JerkAtTheEndsIs60DOverTCubed) {
  const double T = 0.9;
  const Trajectory traj = Trajectory::min_jerk(kA, kB, T);
  const Eigen::Vector3d j = 60.0 * (kB - kA) / (T * T * T);
  EXPECT_TRUE(cf::near(traj.at(0.0).jerk, j, 1e-12));
  EXPECT_TRUE(cf::near(traj.at(T).jerk, j, 1e-12));
  EXPECT_TRUE(cf::near(traj.at(T / 2.0).jerk, -0.5 * j, 1e-12));  // 60 - 180 + 90 = -30
}

TEST(MinJerkTrajectory, DerivativesMatchCentralDifferences) {
  const Trajectory traj = Trajectory::min_jerk(kA, kC, 1.2);
  for (double t : times(1.2, 60)) {
    if (t <= 1e-4 || t >= 1.2 - 1e-4) continue;
    EXPECT_TRUE(cf::consistent_by_differences([&traj](double x) { return traj.at(x); }, t));
  }
}

TEST(MinJerkTrajectory, RestsOutsideItsInterval) {
  const Trajectory traj = Trajectory::min_jerk(kA, kB, 1.0);
  for (double t : {-1e6, -1.0, -1e-9}) EXPECT_TRUE(cf::same_point(traj.at(t), at_rest(kA), 0.0));
  for (double t : {1.0 + 1e-9, 2.0, 1e6}) EXPECT_TRUE(cf::same_point(traj.at(t), at_rest(kB), 0.0));
  EXPECT_TRUE(cf::same_point(traj.at(std::numeric_limits<double>::quiet_NaN()), at_rest(kA), 0.0));
}

TEST(MinJerkTrajectory, ZeroDistanceStaysPut) {
  const Trajectory traj = Trajectory::min_jerk(kC, kC, 1.5);
  for (double t : times(1.5, 100, 0.5)) EXPECT_TRUE(cf::same_point(traj.at(t), at_rest(kC), 1e-15));
  EXPECT_EQ(traj.jerk_cost(), 0.0);
  EXPECT_EQ(traj.path_length_m(), 0.0);
}

TEST(MinJerkTrajectory, NonPositiveDurationIsAStepAtZero) {
  for (double T : {0.0, -2.0, std::numeric_limits<double>::quiet_NaN()}) {
    const Trajectory traj = Trajectory::min_jerk(kA, kB, T);
    EXPECT_EQ(traj.duration_s(), 0.0) << T;
    EXPECT_TRUE(cf::same_point(traj.at(-1.0), at_rest(kA), 0.0)) << T;
    EXPECT_TRUE(cf::same_point(traj.at(-1e-12), at_rest(kA), 0.0)) << T;
    EXPECT_TRUE(cf::same_point(traj.at(0.0), at_rest(kB), 0.0)) << T;
    EXPECT_TRUE(cf::same_point(traj.at(1.0), at_rest(kB), 0.0)) << T;
    EXPECT_EQ(traj.end(), kB);
    EXPECT_EQ(traj.jerk_cost(), 0.0);
  }
}

TEST(MinJerkTrajectory, PathLengthIsTheDistance) {
  for (double T : {0.3, 1.0, 4.0}) {
    const Trajectory traj = Trajectory::min_jerk(kA, kB, T);
    EXPECT_NEAR(traj.path_length_m(), (kB - kA).norm(), 1e-9) << T;
  }
}

// ---- tau7 (Amirabdollahian eqs 3-11). ----

TEST(Tau7Trajectory, MinimumJerkRatioEqualsMinJerk) {
  for (double T : {0.4, 1.0, 2.2}) {
    const Trajectory traj = build(tau7(kA, kB, T, 15.0 / 16.0));
    for (double t : times(T, 400, 0.1)) {
      EXPECT_TRUE(cf::same_point(traj.at(t), cf::min_jerk(kA, kB, T, t), 1e-12))
          << "T " << T << " t " << t;
    }
    const double D = (kB - kA).norm();
    EXPECT_NEAR(traj.jerk_cost(), 720.0 * D * D / std::pow(T, 5),
                1e-12 * 720.0 * D * D / std::pow(T, 5));
  }
}

TEST(Tau7Trajectory, IsEquation3UnderTheLinearMap) {
  for (double r : {0.0, 0.3, 0.7, 1.05, 35.0 / 32.0}) {
    const double T = 1.3;
    const Trajectory traj = build(tau7(kA, kC, T, r));
    for (double t : times(T, 200, 0.1)) {
      EXPECT_TRUE(
          cf::same_point(traj.at(t), cf::tau7_mapped(kA, kC, r, cf::linear_map(T, t)), 1e-12))
          << "r " << r << " t " << t;
    }
  }
}

TEST(Tau7Trajectory, MidSpeedIsTwiceRDOverT) {
  // tau' = 2 / T under the linear map, so eq 5's mid velocity b = r D becomes 2 r D / T.
  for (double r : {0.0, 0.5, 0.7, 1.05, 35.0 / 32.0}) {
    for (double T : {0.5, 2.0}) {
      const Trajectory traj = build(tau7(kA, kB, T, r));
      const Eigen::Vector3d D = kB - kA;
      EXPECT_TRUE(cf::near(traj.at(T / 2.0).velocity, 2.0 * r * D / T, 1e-12)) << r;
      EXPECT_TRUE(cf::near(traj.at(T / 2.0).position, 0.5 * (kA + kB), 1e-12)) << r;
      EXPECT_TRUE(same_state(traj.at(0.0), at_rest(kA), 1e-12)) << r;
      EXPECT_TRUE(same_state(traj.at(T), at_rest(kB), 1e-12)) << r;
    }
  }
}

TEST(Tau7Trajectory, JerkCostIsEquation10ScaledToTime) {
  // jerk = p''' (2/T)^3 Delta and dt = (T/2) dtau: J = |Delta|^2 (2/T)^5 J_param.
  for (double r : {0.0, 0.6, 15.0 / 16.0, 1.05}) {
    for (double T : {0.5, 1.0, 3.0}) {
      const double D2 = (kB - kA).squaredNorm();
      const double exact = D2 * std::pow(2.0 / T, 5) * cf::tau7_jerk_param(r);
      EXPECT_NEAR(build(tau7(kA, kB, T, r)).jerk_cost(), exact, 1e-12 * exact) << r << " " << T;
    }
  }
}

TEST(Tau7Trajectory, DerivativesMatchCentralDifferences) {
  for (double r : {0.0, 0.7, 1.05}) {
    const Trajectory traj = build(tau7(kB, kC, 0.8, r));
    for (double t : times(0.8, 40)) {
      if (t <= 1e-4 || t >= 0.8 - 1e-4) continue;
      EXPECT_TRUE(cf::consistent_by_differences([&traj](double x) { return traj.at(x); }, t)) << r;
    }
  }
}

TEST(Tau7Trajectory, RejectsRatiosOutsideTheMonotonicRange) {
  for (double r : {-0.1, 35.0 / 32.0 + 1e-6, 3.0, std::numeric_limits<double>::quiet_NaN()}) {
    const Error e = rejection(tau7(kA, kB, 1.0, r));
    EXPECT_EQ(e.field, "mid_velocity_ratio") << r;
    EXPECT_NE(e.message.find("mid_velocity_ratio"), std::string::npos) << e.message;
  }
  auto r = Trajectory::build(tau7(kA, kB, 1.0, 5.0), "spec");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().field, "spec.mid_velocity_ratio");
}

// ---- Up and over (Amirabdollahian eqs 12-18). ----

TEST(UpAndOverTrajectory, LiftsTheHorizontalMovementByHTimesOneMinusTauSquaredCubed) {
  const double T = 2.0;
  const double H = 0.08;
  for (double r : {0.5, 15.0 / 16.0, 1.05}) {
    const Trajectory over = build(up_and_over(kA, kB, T, H, r));
    const Trajectory flat = build(tau7(kA, kB, T, r));
    for (double t : times(T, 200, 0.1)) {
      const double tau = cf::linear_map(T, t).tau;
      const double lift = H * std::pow(1.0 - tau * tau, 3);
      const Eigen::Vector3d diff = over.at(t).position - flat.at(t).position;
      EXPECT_NEAR(diff.x(), 0.0, 1e-15);
      EXPECT_NEAR(diff.y(), 0.0, 1e-15);
      EXPECT_NEAR(diff.z(), lift, 1e-12) << "t " << t;
      EXPECT_TRUE(cf::same_point(over.at(t),
                                 cf::up_and_over_mapped(kA, kB, r, H, cf::linear_map(T, t)), 1e-12))
          << "t " << t;
    }
  }
}

TEST(UpAndOverTrajectory, LiftIsHAtTheMiddleForEndsAtTheSameHeight) {
  const Eigen::Vector3d from(0.1, -0.1, 0.05);
  const Eigen::Vector3d to(-0.1, 0.2, 0.05);
  for (double H : {0.05, 0.2, -0.03}) {
    const Trajectory traj = build(up_and_over(from, to, 1.5, H));
    const TrajectoryPoint mid = traj.at(0.75);
    EXPECT_NEAR(mid.position.z(), 0.05 + H, 1e-12) << H;
    EXPECT_NEAR(mid.velocity.z(), 0.0, 1e-12) << H;  // the top of the arc
    EXPECT_NEAR(mid.position.x(), 0.0, 1e-12);       // horizontally halfway
    EXPECT_NEAR(mid.position.y(), 0.05, 1e-12);
    // Highest there.
    for (double t : times(1.5, 300)) {
      if (H > 0) {
        EXPECT_LE(traj.at(t).position.z(), 0.05 + H + 1e-15);
      } else {
        EXPECT_GE(traj.at(t).position.z(), 0.05 + H - 1e-15);
      }
    }
  }
}

TEST(UpAndOverTrajectory, StartsAndEndsAtRestOnItsEndPoints) {
  for (double r : {0.0, 0.7, 15.0 / 16.0, 35.0 / 32.0}) {
    const Trajectory traj = build(up_and_over(kA, kC, 1.2, 0.1, r));
    EXPECT_TRUE(same_state(traj.at(0.0), at_rest(kA), 1e-12)) << r;
    EXPECT_TRUE(same_state(traj.at(1.2), at_rest(kC), 1e-12)) << r;
    EXPECT_TRUE(cf::same_point(traj.at(-0.1), at_rest(kA), 0.0)) << r;
    EXPECT_TRUE(cf::same_point(traj.at(1.3), at_rest(kC), 0.0)) << r;
  }
}

TEST(UpAndOverTrajectory, DerivativesMatchCentralDifferences) {
  const Trajectory traj = build(up_and_over(kA, kC, 1.2, 0.1, 0.8));
  for (double t : times(1.2, 40)) {
    if (t <= 1e-4 || t >= 1.2 - 1e-4) continue;
    EXPECT_TRUE(cf::consistent_by_differences([&traj](double x) { return traj.at(x); }, t));
  }
}

TEST(UpAndOverTrajectory, PathLengthMatchesAFinePolyline) {
  for (double H : {0.05, 0.15}) {
    const Trajectory traj = build(up_and_over(kA, kB, 1.5, H, 0.8));
    const double polyline = polyline_length(traj, 200000);
    EXPECT_NEAR(traj.path_length_m(), polyline, 1e-9 * polyline) << H;
    EXPECT_GT(polyline, (kB - kA).norm());
  }
}

TEST(UpAndOverTrajectory, JerkCostMatchesANumericalIntegral) {
  const Trajectory traj = build(up_and_over(kA, kB, 1.5, 0.1, 0.8));
  const double numeric = simpson_jerk_cost(traj, {0.0, 1.5}, 4000);
  EXPECT_NEAR(traj.jerk_cost(), numeric, 1e-9 * numeric);
}

// ---- The quadratic time map (Amirabdollahian eqs 24-27). ----

TEST(TrajectoryQuadraticTimeMap, IsTheChainRuleOfTheShapeThroughTheMap) {
  const double d = 2.0;
  for (double b : {0.0, 1.0 / d, 2.0 / d, 4.0 / d}) {
    const TrajectorySpec mj =
        with_map(movement(TrajectoryKind::min_jerk, kA, kB, d), TimeMapKind::quadratic, b);
    const TrajectorySpec t7 = with_map(tau7(kA, kB, d, 0.7), TimeMapKind::quadratic, b);
    const TrajectorySpec uo = with_map(up_and_over(kA, kB, d, 0.1, 1.0), TimeMapKind::quadratic, b);
    for (const TrajectorySpec& spec : {mj, t7, uo}) {
      const Trajectory traj = build(spec);
      for (double t : times(d, 200, 0.1)) {
        EXPECT_TRUE(cf::same_point(traj.at(t), expected(spec, t), 1e-12))
            << to_string(spec.kind) << " b " << b << " t " << t;
      }
    }
  }
}

TEST(TrajectoryQuadraticTimeMap, StillStartsAndEndsAtRest) {
  const double d = 1.5;
  for (double b : {0.0, 1.0 / d, 2.0 / d, 4.0 / d}) {
    for (const TrajectorySpec& spec :
         {with_map(movement(TrajectoryKind::min_jerk, kA, kC, d), TimeMapKind::quadratic, b),
          with_map(tau7(kA, kC, d, 1.05), TimeMapKind::quadratic, b),
          with_map(up_and_over(kA, kC, d, 0.05), TimeMapKind::quadratic, b),
          with_map(movement(TrajectoryKind::quintic, kA, kC, d), TimeMapKind::quadratic, b)}) {
      const Trajectory traj = build(spec);
      EXPECT_TRUE(same_state(traj.at(0.0), at_rest(kA), 1e-12)) << to_string(spec.kind) << b;
      EXPECT_TRUE(same_state(traj.at(d), at_rest(kC), 1e-12)) << to_string(spec.kind) << b;
    }
  }
}

TEST(TrajectoryQuadraticTimeMap, DerivativesMatchCentralDifferences) {
  const double d = 1.5;
  for (double b : {0.0, 0.5, 4.0 / d}) {
    for (const TrajectorySpec& spec :
         {with_map(movement(TrajectoryKind::min_jerk, kA, kC, d), TimeMapKind::quadratic, b),
          with_map(tau7(kA, kC, d, 0.6), TimeMapKind::quadratic, b),
          with_map(up_and_over(kA, kC, d, 0.05), TimeMapKind::quadratic, b)}) {
      const Trajectory traj = build(spec);
      for (double t : times(d, 40)) {
        if (t <= 1e-4 || t >= d - 1e-4) continue;
        EXPECT_TRUE(cf::consistent_by_differences([&traj](double x) { return traj.at(x); }, t))
            << to_string(spec.kind) << " b " << b;
      }
    }
  }
}

TEST(TrajectoryQuadraticTimeMap, BTwoOverDIsTheLinearMap) {
  const double d = 1.7;
  const Trajectory linear = build(tau7(kA, kB, d, 0.8));
  const Trajectory quadratic = build(with_map(tau7(kA, kB, d, 0.8), TimeMapKind::quadratic, 2 / d));
  for (double t : times(d, 200, 0.1)) {
    EXPECT_TRUE(cf::same_point(quadratic.at(t), linear.at(t), 1e-12)) << t;
  }
}

TEST(TrajectoryQuadraticTimeMap, InitialRateBShiftsTheSpeedProfile) {
  // With b < 2/d tau starts slower, so the movement is behind the linear one at every inner
  // instant; with b > 2/d it is ahead.
  const double d = 2.0;
  const Trajectory linear = Trajectory::min_jerk(kA, kB, d);
  const Trajectory slow =
      build(with_map(movement(TrajectoryKind::min_jerk, kA, kB, d), TimeMapKind::quadratic, 0.2));
  const Trajectory fast =
      build(with_map(movement(TrajectoryKind::min_jerk, kA, kB, d), TimeMapKind::quadratic, 1.8));
  const Eigen::Vector3d D = kB - kA;
  for (double t : times(d, 50)) {
    if (t <= 0.0 || t >= d) continue;
    const double l = (linear.at(t).position - kA).dot(D);
    EXPECT_LT((slow.at(t).position - kA).dot(D), l) << t;
    EXPECT_GT((fast.at(t).position - kA).dot(D), l) << t;
  }
}

TEST(TrajectoryQuadraticTimeMap, JerkCostMatchesAFineNumericalIntegral) {
  const double d = 1.4;
  for (double b : {0.0, 0.9, 4.0 / d}) {
    const Trajectory traj = build(with_map(tau7(kA, kB, d, 0.7), TimeMapKind::quadratic, b));
    const double numeric = simpson_jerk_cost(traj, {0.0, d}, 20000);
    EXPECT_NEAR(traj.jerk_cost(), numeric, 1e-9 * numeric) << b;
    // The minimum-jerk movement is the least-jerk one between these ends in this time.
    EXPECT_GT(traj.jerk_cost(), Trajectory::min_jerk(kA, kB, d).jerk_cost());
  }
}

TEST(TrajectoryQuadraticTimeMap, RejectsBOutsideTheMonotonicRangeWithTheFieldAndInterval) {
  const Error e = rejection(
      with_map(movement(TrajectoryKind::min_jerk, kA, kB, 2.0), TimeMapKind::quadratic, 5.0));
  EXPECT_EQ(e.field, "time_map.b_per_s");
  EXPECT_EQ(e.message,
            "time_map.b_per_s: 5 is outside [0, 2] for duration_s 2 (tau must be monotonic)");
  EXPECT_NE(e.message.find("time_map.b_per_s"), std::string::npos);
  EXPECT_NE(e.message.find("[0, 2]"), std::string::npos);
  EXPECT_EQ(rejection(with_map(tau7(kA, kB, 2.0, 0.5), TimeMapKind::quadratic, -1e-9)).field,
            "time_map.b_per_s");
  EXPECT_TRUE(Trajectory::build(with_map(movement(TrajectoryKind::min_jerk, kA, kB, 2.0),
                                         TimeMapKind::quadratic, 2.0))
                  .ok());
}

// ---- The progress map (Amirabdollahian section VII, "unlimited time"). ----

TEST(TrajectoryProgressMap, AtTauWithTheLinearStateIsAtT) {
  for (const TrajectorySpec& spec :
       {movement(TrajectoryKind::min_jerk, kA, kB, 1.5), tau7(kA, kB, 1.5, 0.7),
        up_and_over(kA, kB, 1.5, 0.1, 1.0), movement(TrajectoryKind::quintic, kA, kB, 1.5)}) {
    const Trajectory linear = build(spec);
    const Trajectory progress = build(with_map(spec, TimeMapKind::progress));
    EXPECT_TRUE(progress.progress_driven());
    EXPECT_FALSE(linear.progress_driven());
    for (double t : times(1.5, 100)) {
      const cf::Map m = cf::linear_map(1.5, t);
      TauState s;
      s.tau = m.tau;
      s.rate = m.w1;
      EXPECT_TRUE(cf::same_point(progress.at_tau(s), linear.at(t), 1e-12))
          << to_string(spec.kind) << " t " << t;
      // at(t) keeps the nominal, linear pace.
      EXPECT_TRUE(cf::same_point(progress.at(t), linear.at(t), 0.0)) << t;
    }
    EXPECT_NEAR(progress.jerk_cost(), linear.jerk_cost(), 1e-12 * linear.jerk_cost());
  }
}

TEST(TrajectoryProgressMap, AtTauFollowsTheCallersRates) {
  const Trajectory traj = build(with_map(tau7(kA, kC, 3.0, 0.9), TimeMapKind::progress));
  for (int i = 0; i <= 20; ++i) {
    TauState s;
    s.tau = -1.0 + 0.1 * i;
    s.rate = 0.05 * i;
    s.rate2 = 0.3 - 0.02 * i;
    s.rate3 = -0.1 + 0.01 * i;
    EXPECT_TRUE(cf::same_point(
        traj.at_tau(s), cf::tau7_mapped(kA, kC, 0.9, {s.tau, s.rate, s.rate2, s.rate3}), 1e-12))
        << s.tau;
  }
  // A paused caller (zero rate) holds the point still.
  TauState paused;
  paused.tau = 0.2;
  const TrajectoryPoint p = traj.at_tau(paused);
  EXPECT_EQ(p.velocity, Eigen::Vector3d::Zero());
  EXPECT_EQ(p.acceleration, Eigen::Vector3d::Zero());
}

TEST(TrajectoryProgressMap, IsRejectedInsideASuperposition) {
  const Error e = rejection(superposition(
      {movement(TrajectoryKind::min_jerk, kA, kB, 1.0),
       with_map(movement(TrajectoryKind::min_jerk, kB, kC, 1.0, 0.5), TimeMapKind::progress)}));
  EXPECT_EQ(e.field, "components[1].time_map.kind");
  EXPECT_NE(e.message.find("progress"), std::string::npos);
}

// ---- Superposition (Amirabdollahian eqs 16-18, Flash and Henis). ----

TEST(SuperpositionTrajectory, IsTheSumOfItsComponents) {
  const TrajectorySpec spec = superposition({
      movement(TrajectoryKind::min_jerk, kA, kB, 1.2),
      up_and_over(kB, kB, 0.8, 0.05, 1.0),  // starts at 0: lift on top of the first
      with_map(tau7(kC, kA, 0.9, 0.6), TimeMapKind::quadratic, 1.0),
  });
  TrajectorySpec s = spec;
  s.components[2].start_s = 0.7;
  const Trajectory traj = build(s);
  EXPECT_DOUBLE_EQ(traj.duration_s(), 1.6);
  for (double t : times(1.6, 320, 0.2)) {
    // Written out: first absolute, the others displacements from their own start points.
    TrajectoryPoint sum = cf::min_jerk(kA, kB, 1.2, t);
    const TrajectoryPoint lift = cf::up_and_over_mapped(kB, kB, 1.0, 0.05, cf::linear_map(0.8, t));
    const TrajectoryPoint third =
        cf::tau7_mapped(kC, kA, 0.6, cf::quadratic_map(0.9, 1.0, t - 0.7));
    sum.position += (lift.position - kB) + (third.position - kC);
    sum.velocity += lift.velocity + third.velocity;
    sum.acceleration += lift.acceleration + third.acceleration;
    sum.jerk += lift.jerk + third.jerk;
    EXPECT_TRUE(cf::same_point(traj.at(t), sum, 1e-12)) << t;
    EXPECT_TRUE(cf::same_point(traj.at(t), expected(s, t), 1e-12)) << t;
  }
  EXPECT_TRUE(cf::near(traj.end(), kB + (kA - kC), 1e-12));
  EXPECT_TRUE(cf::near(traj.start(), kA, 1e-12));
}

TEST(SuperpositionTrajectory, ALaterComponentAddsOnlyItsDisplacement) {
  // Moving a later component's end points together changes nothing.
  const TrajectorySpec a = superposition({movement(TrajectoryKind::min_jerk, kA, kB, 1.0),
                                          movement(TrajectoryKind::min_jerk, kB, kC, 1.0, 0.3)});
  TrajectorySpec b = a;
  b.components[1].from.p += Eigen::Vector3d(1.0, -2.0, 3.0);
  b.components[1].to.p += Eigen::Vector3d(1.0, -2.0, 3.0);
  const Trajectory ta = build(a);
  const Trajectory tb = build(b);
  for (double t : times(1.3, 100, 0.1)) EXPECT_TRUE(cf::same_point(ta.at(t), tb.at(t), 1e-12)) << t;
}

TEST(SuperpositionTrajectory, LaterComponentIsZeroBeforeItsStartAndConstantAfterItsEnd) {
  const Trajectory traj = build(
      superposition({movement(TrajectoryKind::min_jerk, kA, kB, 3.0), tau7(kB, kC, 0.5, 0.8)}));
  TrajectorySpec late = tau7(kB, kC, 0.5, 0.8);
  late.start_s = 1.0;
  const Trajectory shifted =
      build(superposition({movement(TrajectoryKind::min_jerk, kA, kB, 3.0), late}));
  for (double t : times(3.0, 300)) {
    const TrajectoryPoint base = cf::min_jerk(kA, kB, 3.0, t);
    if (t < 1.0) {
      EXPECT_TRUE(cf::same_point(shifted.at(t), base, 1e-12)) << t;
    } else if (t > 1.5) {
      TrajectoryPoint moved = base;
      moved.position += kC - kB;
      EXPECT_TRUE(cf::same_point(shifted.at(t), moved, 1e-12)) << t;
    }
  }
  EXPECT_DOUBLE_EQ(traj.duration_s(), 3.0);
  EXPECT_TRUE(cf::near(traj.end(), kB + (kC - kB), 1e-12));
}

TEST(SuperpositionTrajectory, FlashHenisTargetSwitchIsSmoothAndEndsAtTheNewTarget) {
  const double d1 = 1.0;
  const double d2 = 0.9;
  for (double s : {0.2, 0.5, 0.8}) {
    TrajectorySpec second = movement(TrajectoryKind::min_jerk, kB, kC, d2, s);
    const Trajectory traj =
        build(superposition({movement(TrajectoryKind::min_jerk, kA, kB, d1), second}));
    EXPECT_DOUBLE_EQ(traj.duration_s(), s + d2);
    const TrajectoryPoint before = traj.at(s - 1e-9);
    const TrajectoryPoint after = traj.at(s + 1e-9);
    EXPECT_LT((after.position - before.position).norm(), 1e-8) << s;
    EXPECT_LT((after.velocity - before.velocity).norm(), 1e-8) << s;
    EXPECT_LT((after.acceleration - before.acceleration).norm(), 2e-7) << s;
    // The jerk steps by the new movement's initial jerk 60 (C - B) / d2^3.
    EXPECT_TRUE(cf::near(after.jerk - before.jerk, 60.0 * (kC - kB) / (d2 * d2 * d2), 1e-6)) << s;
    EXPECT_TRUE(same_state(traj.at(s + d2), at_rest(kC), 1e-12)) << s;
    EXPECT_TRUE(cf::near(traj.end(), kC, 1e-12));
    EXPECT_TRUE(same_state(traj.at(0.0), at_rest(kA), 1e-12)) << s;
    for (double t : times(s + d2, 200, 0.1)) {
      TrajectoryPoint sum = cf::min_jerk(kA, kB, d1, t);
      const TrajectoryPoint q = cf::min_jerk(kB, kC, d2, t - s);
      sum.position += q.position - kB;
      sum.velocity += q.velocity;
      sum.acceleration += q.acceleration;
      sum.jerk += q.jerk;
      EXPECT_TRUE(cf::same_point(traj.at(t), sum, 1e-12)) << "s " << s << " t " << t;
    }
  }
}

TEST(SuperpositionTrajectory, JerkCostMatchesAFineNumericalIntegral) {
  const double d1 = 1.0;
  const double d2 = 0.9;
  const double s = 0.4;
  const Trajectory traj = build(superposition({movement(TrajectoryKind::min_jerk, kA, kB, d1),
                                               movement(TrajectoryKind::min_jerk, kB, kC, d2, s)}));
  const double numeric = simpson_jerk_cost(traj, {0.0, s, d1, s + d2}, 4000);
  EXPECT_NEAR(traj.jerk_cost(), numeric, 1e-8 * numeric);
  // Not the sum of the parts: the overlapping jerks interact.
  const double parts =
      Trajectory::min_jerk(kA, kB, d1).jerk_cost() + Trajectory::min_jerk(kB, kC, d2).jerk_cost();
  EXPECT_GT(std::abs(traj.jerk_cost() - parts), 1e-3 * parts);

  // A richer one, with tau7, a lift and a quadratic map, nested.
  TrajectorySpec inner =
      superposition({with_map(tau7(kB, kC, 0.7, 0.5), TimeMapKind::quadratic, 2.5),
                     up_and_over(kC, kC, 0.6, 0.05)});
  inner.start_s = 0.3;
  inner.components[1].start_s = 0.2;
  const Trajectory rich =
      build(superposition({movement(TrajectoryKind::min_jerk, kA, kB, 1.2), inner}));
  const double rich_numeric = simpson_jerk_cost(rich, {0.0, 0.3, 0.5, 1.0, 1.1, 1.2}, 4000);
  EXPECT_NEAR(rich.jerk_cost(), rich_numeric, 1e-8 * rich_numeric);
}

TEST(SuperpositionTrajectory, NestedSuperpositionsFlattenIntoTheSameSum) {
  TrajectorySpec inner = superposition(
      {movement(TrajectoryKind::min_jerk, kB, kC, 0.6, 0.1), up_and_over(kC, kA, 0.5, 0.04, 0.8)});
  inner.components[1].start_s = 0.4;
  inner.start_s = 0.3;
  const TrajectorySpec nested =
      superposition({movement(TrajectoryKind::min_jerk, kA, kB, 1.0), inner});
  TrajectorySpec flat_second = inner.components[0];
  flat_second.start_s = 0.4;
  TrajectorySpec flat_third = inner.components[1];
  flat_third.start_s = 0.7;
  const TrajectorySpec flat =
      superposition({movement(TrajectoryKind::min_jerk, kA, kB, 1.0), flat_second, flat_third});
  const Trajectory a = build(nested);
  const Trajectory b = build(flat);
  EXPECT_EQ(a.segments().size(), 3u);
  EXPECT_DOUBLE_EQ(a.duration_s(), 1.2);
  EXPECT_DOUBLE_EQ(b.duration_s(), 1.2);
  for (double t : times(1.2, 240, 0.1)) {
    EXPECT_TRUE(cf::same_point(a.at(t), b.at(t), 1e-12)) << t;
    EXPECT_TRUE(cf::same_point(a.at(t), expected(nested, t), 1e-12)) << t;
  }
  EXPECT_TRUE(cf::near(a.end(), kB + (kC - kB) + (kA - kC), 1e-12));
}

TEST(SuperpositionTrajectory, FirstComponentMayStartLate) {
  TrajectorySpec first = movement(TrajectoryKind::min_jerk, kA, kB, 1.0, 0.5);
  const Trajectory traj = build(superposition({first}));
  EXPECT_DOUBLE_EQ(traj.duration_s(), 1.5);
  EXPECT_TRUE(cf::same_point(traj.at(0.2), at_rest(kA), 0.0));
  for (double t : times(1.5, 100)) {
    EXPECT_TRUE(cf::same_point(traj.at(t), cf::min_jerk(kA, kB, 1.0, t - 0.5), 1e-12)) << t;
  }
}

TEST(SuperpositionTrajectory, AMovingQuinticMayLeadOffAndTheLastMayEndMoving) {
  TrajectorySpec lead = movement(TrajectoryKind::quintic, kA, kB, 1.0);
  lead.from.v = Eigen::Vector3d(0.1, 0.2, -0.1);
  lead.from.a = Eigen::Vector3d(0.3, 0.0, 0.0);
  TrajectorySpec tail = movement(TrajectoryKind::quintic, kB, kC, 1.0, 0.6);
  tail.to.v = Eigen::Vector3d(0.0, -0.2, 0.1);
  tail.to.a = Eigen::Vector3d(0.0, 0.5, 0.0);
  const TrajectorySpec spec = superposition({lead, tail});
  const Trajectory traj = build(spec);
  TrajectoryPoint start = at_rest(kA);
  start.velocity = lead.from.v;
  start.acceleration = lead.from.a;
  TrajectoryPoint end = at_rest(kC);
  end.velocity = tail.to.v;
  end.acceleration = tail.to.a;
  EXPECT_TRUE(same_state(traj.at(0.0), start, 1e-12));
  EXPECT_TRUE(same_state(traj.at(1.6), end, 1e-12));
  for (double t : times(1.6, 160)) {
    EXPECT_TRUE(cf::same_point(traj.at(t), expected(spec, t), 1e-12)) << t;
  }
}

TEST(SuperpositionTrajectory, RejectsALaterQuinticThatStartsMoving) {
  TrajectorySpec later = movement(TrajectoryKind::quintic, kB, kC, 1.0, 0.5);
  later.from.v = Eigen::Vector3d(0.1, 0.0, 0.0);
  const Error e =
      rejection(superposition({movement(TrajectoryKind::min_jerk, kA, kB, 1.0), later}));
  EXPECT_EQ(e.field, "components[1].from");
}

TEST(SuperpositionTrajectory, RejectsAComponentThatEndsMovingBeforeTheEnd) {
  TrajectorySpec first = movement(TrajectoryKind::quintic, kA, kB, 1.0);
  first.to.v = Eigen::Vector3d(0.1, 0.0, 0.0);
  const Error e =
      rejection(superposition({first, movement(TrajectoryKind::min_jerk, kB, kC, 1.0, 0.5)}));
  EXPECT_EQ(e.field, "components[0].to");
}

TEST(SuperpositionTrajectory, RejectsEmptyTooManyAndTooDeep) {
  EXPECT_EQ(rejection(superposition({})).field, "components");
  std::vector<TrajectorySpec> many(TrajectoryLimits::kMaxComponents + 1,
                                   movement(TrajectoryKind::min_jerk, kA, kB, 1.0));
  EXPECT_EQ(rejection(superposition(many)).field, "components");
  many.pop_back();
  const Trajectory full = build(superposition(many));
  EXPECT_EQ(full.segments().size(), TrajectoryLimits::kMaxComponents);
  EXPECT_TRUE(cf::near(full.end(),
                       kB + static_cast<double>(TrajectoryLimits::kMaxComponents - 1) * (kB - kA),
                       1e-12));

  TrajectorySpec deep = movement(TrajectoryKind::min_jerk, kA, kB, 1.0);
  for (int i = 0; i < TrajectoryLimits::kMaxNesting; ++i) deep = superposition({deep});
  EXPECT_TRUE(Trajectory::build(deep).ok());
  deep = superposition({deep});
  const Error e = rejection(deep);
  EXPECT_NE(e.field.find("components[0]"), std::string::npos) << e.field;
}

// ---- Rejections name the field by its path. ----

TEST(Trajectory, RejectionsNameTheFieldByPath) {
  TrajectorySpec nan_from = movement(TrajectoryKind::min_jerk, kA, kB, 1.0);
  nan_from.from.p.y() = std::numeric_limits<double>::quiet_NaN();
  Error e = rejection(nan_from);
  EXPECT_EQ(e.field, "from");
  EXPECT_NE(e.message.find("from[1]"), std::string::npos) << e.message;

  auto r = Trajectory::build(nan_from, "exercise.spec");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().field, "exercise.spec.from");

  for (double d : {0.0, -1.0}) {
    e = rejection(movement(TrajectoryKind::min_jerk, kA, kB, d));
    EXPECT_EQ(e.field, "duration_s") << d;
    EXPECT_NE(e.message.find("greater than 0"), std::string::npos) << e.message;
  }

  TrajectorySpec started = movement(TrajectoryKind::min_jerk, kA, kB, 1.0, 0.2);
  EXPECT_EQ(rejection(started).field, "start_s");

  TrajectorySpec bad = movement(TrajectoryKind::min_jerk, kA, kB, 1.0, 0.2);
  bad.to.p.x() = std::numeric_limits<double>::infinity();
  e = rejection(superposition({movement(TrajectoryKind::min_jerk, kA, kB, 1.0), bad}));
  EXPECT_EQ(e.field, "components[1].to");
}

// ---- Seeded random property test over every kind. ----

class RandomSpecs {
 public:
  explicit RandomSpecs(unsigned seed) : rng_(seed) {}

  double uniform(double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(rng_);
  }
  int pick(int n) { return std::uniform_int_distribution<int>(0, n - 1)(rng_); }
  Eigen::Vector3d position() {
    return {uniform(-0.3, 0.3), uniform(-0.3, 0.3), uniform(-0.3, 0.3)};
  }
  Eigen::Vector3d rate(double scale) {
    return {uniform(-scale, scale), uniform(-scale, scale), uniform(-scale, scale)};
  }

  // A rest-to-rest movement (optionally a moving-start quintic), any map but progress unless
  // allowed.
  TrajectorySpec movement_spec(bool allow_progress, bool allow_moving) {
    TrajectorySpec s;
    const int kind = pick(4);
    s.kind = kind == 0   ? TrajectoryKind::min_jerk
             : kind == 1 ? TrajectoryKind::tau7
             : kind == 2 ? TrajectoryKind::up_and_over
                         : TrajectoryKind::quintic;
    s.from.p = position();
    s.to.p = position();
    s.duration_s = uniform(0.3, 5.0);
    s.mid_velocity_ratio = uniform(0.0, 35.0 / 32.0);
    s.height_m = uniform(-0.2, 0.3);
    const int map = pick(allow_progress ? 3 : 2);
    s.time_map.kind = map == 0   ? TimeMapKind::linear
                      : map == 1 ? TimeMapKind::quadratic
                                 : TimeMapKind::progress;
    s.time_map.b_per_s = uniform(0.0, 4.0 / s.duration_s);
    if (s.kind == TrajectoryKind::quintic && allow_moving && pick(2) == 0) {
      s.from.v = rate(0.5);
      s.from.a = rate(2.0);
      s.to.v = rate(0.5);
      s.to.a = rate(2.0);
      s.time_map.kind = TimeMapKind::linear;
    }
    return s;
  }

  TrajectorySpec superposition_spec(int depth) {
    TrajectorySpec s;
    s.kind = TrajectoryKind::superposition;
    const int n = 2 + pick(2);
    for (int i = 0; i < n; ++i) {
      TrajectorySpec c =
          depth < 2 && pick(4) == 0 ? superposition_spec(depth + 1) : movement_spec(false, false);
      c.start_s = uniform(0.0, 1.5);
      s.components.push_back(std::move(c));
    }
    return s;
  }

 private:
  std::mt19937 rng_;
};

// Where a spec ends: the first movement's end plus every later one's displacement.
Eigen::Vector3d expected_end(const TrajectorySpec& spec) {
  std::vector<Leaf> all;
  leaves(spec, 0.0, all);
  Eigen::Vector3d end = all[0].spec->to.p;
  for (std::size_t i = 1; i < all.size(); ++i) end += all[i].spec->to.p - all[i].spec->from.p;
  return end;
}

TEST(TrajectoryRandomProperties, EveryKindIsFiniteMeetsItsBoundariesAndMatchesTheClosedForms) {
  RandomSpecs random(12345);
  int built = 0;
  for (int n = 0; n < 3000; ++n) {
    const bool is_superposition = random.pick(3) == 0;
    const TrajectorySpec spec =
        is_superposition ? random.superposition_spec(0) : random.movement_spec(true, true);
    auto r = Trajectory::build(spec);
    ASSERT_TRUE(r.ok()) << "spec " << n << ": " << r.error().message;
    ++built;
    const Trajectory& traj = *r;
    std::vector<Leaf> all;
    leaves(spec, 0.0, all);
    const TrajectorySpec& first = *all[0].spec;
    double end_s = 0.0;
    for (const Leaf& l : all) end_s = std::max(end_s, l.start_s + l.spec->duration_s);
    EXPECT_NEAR(traj.duration_s(), end_s, 1e-12) << n;

    // Start and end states.
    TrajectoryPoint start = at_rest(first.from.p);
    if (all[0].start_s == 0.0) {
      start.velocity = first.from.v;
      start.acceleration = first.from.a;
    }
    TrajectoryPoint end = at_rest(expected_end(spec));
    if (!is_superposition) {
      end.velocity = first.to.v;
      end.acceleration = first.to.a;
    }
    EXPECT_TRUE(same_state(traj.at(0.0), start, 1e-12)) << n << " " << to_string(spec.kind);
    EXPECT_TRUE(same_state(traj.at(traj.duration_s()), end, 1e-12))
        << n << " " << to_string(spec.kind);
    EXPECT_TRUE(cf::near(traj.start(), start.position, 1e-12)) << n;
    EXPECT_TRUE(cf::near(traj.end(), end.position, 1e-12)) << n;

    // ~50 samples across and beyond it: finite, and the closed forms.
    for (double t : times(traj.duration_s(), 50, 0.1)) {
      const TrajectoryPoint p = traj.at(t);
      ASSERT_TRUE(cf::all_finite(p)) << n << " t " << t;
      EXPECT_TRUE(cf::same_point(p, expected(spec, t), 1e-10)) << n << " t " << t;
    }
    if (traj.progress_driven()) {
      TauState s;
      s.tau = random.uniform(-1.0, 1.0);
      s.rate = random.uniform(0.0, 2.0);
      s.rate2 = random.uniform(-1.0, 1.0);
      s.rate3 = random.uniform(-1.0, 1.0);
      EXPECT_TRUE(cf::all_finite(traj.at_tau(s))) << n;
    }
    if (n % 10 == 0) {
      EXPECT_TRUE(std::isfinite(traj.jerk_cost())) << n;
      EXPECT_TRUE(std::isfinite(traj.path_length_m())) << n;
      EXPECT_GE(traj.path_length_m(), (traj.end() - traj.start()).norm() - 1e-12) << n;
    }
  }
  EXPECT_EQ(built, 3000);
}

// ---- Real-time safety. ----

TEST(Trajectory, AtAllocatesNothing) {
  TrajectorySpec inner =
      superposition({with_map(tau7(kB, kC, 0.7, 0.5), TimeMapKind::quadratic, 2.5),
                     up_and_over(kC, kC, 0.6, 0.05)});
  inner.start_s = 0.3;
  TrajectorySpec quintic = movement(TrajectoryKind::quintic, kA, kB, 0.8, 1.0);
  quintic.to.v = Eigen::Vector3d(0.1, 0.0, 0.0);  // ends moving, with the superposition
  const Trajectory traj =
      build(superposition({movement(TrajectoryKind::min_jerk, kA, kB, 1.2), inner, quintic}));
  const Trajectory progress = build(with_map(tau7(kA, kB, 1.0, 0.8), TimeMapKind::progress));
  ASSERT_EQ(traj.segments().size(), 4u);
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  long allocations = -1;
  {
    const bead::testing::ScopedAllocationCount count;
    for (int i = 0; i < 20000; ++i) {
      const double t = -0.1 + 2.0 * i / 20000.0;
      const TrajectoryPoint p = traj.at(t);
      sum += p.position + p.velocity + p.acceleration + p.jerk;
      TauState s;
      s.tau = -1.0 + 2.0 * i / 20000.0;
      s.rate = 1.0;
      sum += progress.at_tau(s).position;
    }
    allocations = count.count();
  }
  EXPECT_EQ(allocations, 0);
  EXPECT_TRUE(sum.allFinite());
  // The counter is live in this binary: building a trajectory does allocate.
  long control = 0;
  {
    const bead::testing::ScopedAllocationCount count;
    const Trajectory copy = Trajectory::min_jerk(kA, kB, 1.0);
    control = count.count();
  }
  EXPECT_GT(control, 0);
}

}  // namespace
}  // namespace bead::engine
