#include "engine/trajectory/quintic.hpp"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <random>

#include "closed_forms.hpp"

namespace bead::engine {
namespace {

namespace cf = closed_form;

Eigen::Vector3d random_vector(std::mt19937& rng, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  return {u(rng), u(rng), u(rng)};
}

BoundaryState random_state(std::mt19937& rng, double p, double v, double a) {
  BoundaryState s;
  s.p = random_vector(rng, p);
  s.v = random_vector(rng, v);
  s.a = random_vector(rng, a);
  return s;
}

// The full state at t within tol, relative to each expected magnitude.
void expect_state(const TrajectoryPoint& q, const BoundaryState& s, double tol,
                  const std::string& where) {
  EXPECT_TRUE(cf::near(q.position, s.p, tol)) << where << " position";
  EXPECT_TRUE(cf::near(q.velocity, s.v, tol)) << where << " velocity";
  EXPECT_TRUE(cf::near(q.acceleration, s.a, tol)) << where << " acceleration";
}

TEST(Quintic, ReproducesRandomUnitScaleBoundaryStates) {
  std::mt19937 rng(20240611);
  std::uniform_real_distribution<double> duration(0.3, 5.0);
  for (int i = 0; i < 2000; ++i) {
    const BoundaryState from = random_state(rng, 1.0, 1.0, 1.0);
    const BoundaryState to = random_state(rng, 1.0, 1.0, 1.0);
    const double d = duration(rng);
    const Quintic q(from, to, d);
    EXPECT_EQ(q.duration_s(), d);
    expect_state(q.at(0.0), from, 1e-12, "start " + std::to_string(i));
    expect_state(q.at(d), to, 1e-12, "end " + std::to_string(i));
  }
}

TEST(Quintic, ReproducesRandomLargeBoundaryStates) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> duration(0.01, 10.0);
  for (int i = 0; i < 2000; ++i) {
    const BoundaryState from = random_state(rng, 100.0, 100.0, 1e4);
    const BoundaryState to = random_state(rng, 100.0, 100.0, 1e4);
    const double d = duration(rng);
    const Quintic q(from, to, d);
    expect_state(q.at(0.0), from, 1e-12, "start " + std::to_string(i));
    expect_state(q.at(d), to, 1e-9, "end " + std::to_string(i));
  }
}

TEST(Quintic, CoefficientsSolveTheSixBoundaryConditions) {
  // Fligge eq 6 against a direct solve of x(0), x'(0), x''(0), x(d), x'(d), x''(d) for the
  // coefficients of eq 5, axis by axis.
  std::mt19937 rng(99);
  for (double d : {0.3, 1.0, 2.7}) {
    const BoundaryState from = random_state(rng, 0.3, 0.5, 2.0);
    const BoundaryState to = random_state(rng, 0.3, 0.5, 2.0);
    Eigen::Matrix<double, 6, 6> m = Eigen::Matrix<double, 6, 6>::Zero();
    m(0, 0) = 1.0;
    m(1, 1) = 1.0;
    m(2, 2) = 2.0;
    for (int k = 0; k < 6; ++k) {
      m(3, k) = std::pow(d, k);
      if (k >= 1) m(4, k) = k * std::pow(d, k - 1);
      if (k >= 2) m(5, k) = k * (k - 1) * std::pow(d, k - 2);
    }
    const Quintic q(from, to, d);
    for (int axis = 0; axis < 3; ++axis) {
      Eigen::Matrix<double, 6, 1> rhs;
      rhs << from.p[axis], from.v[axis], from.a[axis], to.p[axis], to.v[axis], to.a[axis];
      const Eigen::Matrix<double, 6, 1> c = m.fullPivLu().solve(rhs);
      for (std::size_t k = 0; k < 6; ++k) {
        EXPECT_TRUE(cf::near(q.coefficients()[k][axis], c[static_cast<int>(k)], 1e-10))
            << "d " << d << " axis " << axis << " a" << k;
      }
    }
  }
}

TEST(Quintic, WithRestingEndsIsMinimumJerk) {
  const Eigen::Vector3d a(0.1, -0.2, 0.05);
  const Eigen::Vector3d b(-0.15, 0.1, 0.3);
  for (double d : {0.3, 1.0, 4.0}) {
    BoundaryState from;
    from.p = a;
    BoundaryState to;
    to.p = b;
    const Quintic q(from, to, d);
    for (int i = 0; i <= 100; ++i) {
      const double t = d * i / 100.0;
      EXPECT_TRUE(cf::same_point(q.at(t), cf::min_jerk(a, b, d, t), 1e-12))
          << "d " << d << " t " << t;
      EXPECT_TRUE(cf::near(q.at(t).position, cf::fligge_eq3_position(a, b, d, t), 1e-12));
    }
  }
}

TEST(Quintic, DerivativesMatchFiniteDifferences) {
  std::mt19937 rng(3);
  for (int i = 0; i < 20; ++i) {
    const Quintic q(random_state(rng, 0.3, 0.5, 2.0), random_state(rng, 0.3, 0.5, 2.0), 1.5);
    for (int k = 0; k <= 30; ++k) {
      const double t = 1.5 * k / 30.0;
      EXPECT_TRUE(cf::consistent_by_differences([&q](double x) { return q.at(x); }, t));
    }
  }
}

TEST(Quintic, IsTheMinimumJerkCurveForItsBoundaryStates) {
  // Adding any eps t^3 (d - t)^3, which keeps all six boundary conditions, raises the integral
  // of the squared jerk: the quintic's jerk is orthogonal to such variations (Fligge eq 5 is the
  // Euler-Lagrange solution).
  std::mt19937 rng(11);
  const double d = 1.2;
  for (int i = 0; i < 5; ++i) {
    const Quintic q(random_state(rng, 0.3, 0.5, 2.0), random_state(rng, 0.3, 0.5, 2.0), d);
    // t^3 (d - t)^3 = d^3 t^3 - 3 d^2 t^4 + 3 d t^5 - t^6, so its third derivative is
    // 6 d^3 - 72 d^2 t + 180 d t^2 - 120 t^3.
    auto variation = [d](double t) {
      return 6.0 * d * d * d - 72.0 * d * d * t + 180.0 * d * t * t - 120.0 * t * t * t;
    };
    auto cost = [&](double eps) {
      return cf::simpson(
          [&](double t) {
            const Eigen::Vector3d j = q.at(t).jerk + eps * variation(t) * Eigen::Vector3d::Ones();
            return j.squaredNorm();
          },
          {0.0, d}, 4000);
    };
    const double base = cost(0.0);
    const double cross =
        cf::simpson([&](double t) { return q.at(t).jerk.sum() * variation(t); }, {0.0, d}, 4000);
    EXPECT_NEAR(cross, 0.0, 1e-9 * std::max(1.0, base));
    EXPECT_GT(cost(0.1), base);
    EXPECT_GT(cost(-0.1), base);
  }
}

TEST(Quintic, DefaultIsEmpty) {
  const Quintic q;
  EXPECT_EQ(q.duration_s(), 0.0);
  for (const auto& c : q.coefficients()) EXPECT_EQ(c, Eigen::Vector3d::Zero());
}

}  // namespace
}  // namespace bead::engine
