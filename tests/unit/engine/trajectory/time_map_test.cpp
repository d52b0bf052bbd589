#include "engine/trajectory/time_map.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

namespace bead::engine {
namespace {

TimeMapSpec quadratic(double b) {
  TimeMapSpec spec;
  spec.kind = TimeMapKind::quadratic;
  spec.b_per_s = b;
  return spec;
}

TEST(TimeMap, LinearMapIsEquation23) {
  for (double d : {0.3, 1.0, 2.5, 7.0}) {
    const TimeMap map(TimeMapSpec{}, d);
    EXPECT_EQ(map.duration_s(), d);
    for (int i = 0; i <= 100; ++i) {
      const double t = d * i / 100.0;
      // eq 23 with t_start = 0, t_end = d.
      const double tau = 1.0 + (2.0 / d) * (t - d);
      const TauState s = map.at(t);
      EXPECT_NEAR(s.tau, tau, 1e-12) << "d " << d << " t " << t;
      EXPECT_NEAR(s.rate, 2.0 / d, 1e-12);
      EXPECT_EQ(s.rate2, 0.0);
      EXPECT_EQ(s.rate3, 0.0);
    }
  }
}

TEST(TimeMap, EndsAreExactAndCarryTheBoundaryRate) {
  for (const TimeMapSpec& spec : {TimeMapSpec{}, quadratic(0.7)}) {
    const double d = 1.7;
    const TimeMap map(spec, d);
    EXPECT_EQ(map.at(0.0).tau, -1.0);
    EXPECT_EQ(map.at(d).tau, 1.0);
    EXPECT_GT(map.at(0.0).rate, 0.0);
    EXPECT_GT(map.at(d).rate, 0.0);
  }
}

TEST(TimeMap, RestsOutsideTheInterval) {
  for (const TimeMapSpec& spec : {TimeMapSpec{}, quadratic(1.0)}) {
    const TimeMap map(spec, 2.0);
    for (double t : {-1e9, -1.0, -1e-12}) {
      const TauState s = map.at(t);
      EXPECT_EQ(s.tau, -1.0);
      EXPECT_EQ(s.rate, 0.0);
      EXPECT_EQ(s.rate2, 0.0);
      EXPECT_EQ(s.rate3, 0.0);
    }
    for (double t : {2.0 + 1e-12, 3.0, 1e9}) {
      const TauState s = map.at(t);
      EXPECT_EQ(s.tau, 1.0);
      EXPECT_EQ(s.rate, 0.0);
      EXPECT_EQ(s.rate2, 0.0);
      EXPECT_EQ(s.rate3, 0.0);
    }
    const TauState nan = map.at(std::numeric_limits<double>::quiet_NaN());
    EXPECT_EQ(nan.tau, -1.0);
    EXPECT_EQ(nan.rate, 0.0);
  }
}

TEST(TimeMap, NonPositiveDurationIsAStepAtZero) {
  for (double d : {0.0, -1.0}) {
    const TimeMap map(TimeMapSpec{}, d);
    EXPECT_EQ(map.at(-1e-9).tau, -1.0);
    EXPECT_EQ(map.at(0.0).tau, 1.0);
    EXPECT_EQ(map.at(0.0).rate, 0.0);
    EXPECT_EQ(map.at(5.0).tau, 1.0);
    EXPECT_EQ(map.at(5.0).rate, 0.0);
  }
}

TEST(TimeMap, QuadraticMapIsEquations24To27) {
  const double d = 2.0;
  for (double b : {0.0, 0.3, 1.0, 1.9, 2.0}) {
    const TimeMap map(quadratic(b), d);
    const double a = 2.0 / (d * d) - b / d;  // eq 27
    for (int i = 0; i <= 200; ++i) {
      const double t = d * i / 200.0;
      const TauState s = map.at(t);
      EXPECT_NEAR(s.tau, a * t * t + b * t - 1.0, 1e-12) << "b " << b << " t " << t;  // eq 24
      EXPECT_NEAR(s.rate, 2.0 * a * t + b, 1e-12);
      EXPECT_NEAR(s.rate2, 2.0 * a, 1e-12);
      EXPECT_EQ(s.rate3, 0.0);
    }
  }
}

TEST(TimeMap, QuadraticTauIsMonotoneFromMinusOneToOneWithInitialRateB) {
  for (double d : {0.3, 1.0, 2.0, 5.0}) {
    for (double factor : {0.0, 1.0, 2.0, 4.0}) {
      const double b = factor / d;
      const TimeMap map(quadratic(b), d);
      EXPECT_EQ(map.at(0.0).tau, -1.0);
      EXPECT_EQ(map.at(d).tau, 1.0);
      EXPECT_NEAR(map.at(0.0).rate, b, 1e-12);
      // tau'(d) = 4/d - b (the monotonicity limit of time_map.hpp).
      EXPECT_NEAR(map.at(d).rate, 4.0 / d - b, 1e-12);
      double previous = -1.0;
      for (int i = 0; i <= 1000; ++i) {
        const double t = d * i / 1000.0;
        const TauState s = map.at(t);
        EXPECT_GE(s.tau, previous) << "d " << d << " b " << b << " t " << t;
        EXPECT_GE(s.rate, -1e-12);
        EXPECT_GE(s.tau, -1.0);
        EXPECT_LE(s.tau, 1.0 + 1e-15);
        previous = s.tau;
      }
    }
  }
}

TEST(TimeMap, QuadraticWithBTwoOverDIsTheLinearMap) {
  for (double d : {0.4, 1.0, 3.0}) {
    const TimeMap linear(TimeMapSpec{}, d);
    const TimeMap quad(quadratic(2.0 / d), d);
    for (int i = -10; i <= 110; ++i) {
      const double t = d * i / 100.0;
      const TauState l = linear.at(t);
      const TauState q = quad.at(t);
      EXPECT_NEAR(q.tau, l.tau, 1e-12);
      EXPECT_NEAR(q.rate, l.rate, 1e-12);
      EXPECT_NEAR(q.rate2, l.rate2, 1e-12);
      EXPECT_NEAR(q.rate3, l.rate3, 1e-12);
    }
  }
}

TEST(TimeMap, QuadraticRatesMatchFiniteDifferences) {
  const double d = 1.3;
  const TimeMap map(quadratic(0.4), d);
  const double h = 1e-6;
  for (int i = 1; i < 50; ++i) {
    const double t = d * i / 50.0;
    const TauState s = map.at(t);
    EXPECT_NEAR(s.rate, (map.at(t + h).tau - map.at(t - h).tau) / (2.0 * h), 1e-8);
    EXPECT_NEAR(s.rate2, (map.at(t + h).rate - map.at(t - h).rate) / (2.0 * h), 1e-8);
  }
}

TEST(TimeMap, ProgressMapIsTimedLikeTheLinearOne) {
  TimeMapSpec progress;
  progress.kind = TimeMapKind::progress;
  const TimeMap p(progress, 2.5);
  const TimeMap l(TimeMapSpec{}, 2.5);
  for (int i = -5; i <= 105; ++i) {
    const double t = 2.5 * i / 100.0;
    EXPECT_EQ(p.at(t).tau, l.at(t).tau);
    EXPECT_EQ(p.at(t).rate, l.at(t).rate);
  }
}

TEST(TimeMap, MaxQuadraticBIsFourOverD) {
  EXPECT_DOUBLE_EQ(max_quadratic_b_per_s(2.0), 2.0);
  EXPECT_DOUBLE_EQ(max_quadratic_b_per_s(0.5), 8.0);
}

TEST(TimeMapCheck, AcceptsTheMonotonicRangeOfB) {
  for (double b : {0.0, 1.0, 2.0}) EXPECT_TRUE(check_time_map(quadratic(b), 2.0, "time_map"));
  EXPECT_TRUE(check_time_map(TimeMapSpec{}, 2.0, "time_map"));
  TimeMapSpec progress;
  progress.kind = TimeMapKind::progress;
  EXPECT_TRUE(check_time_map(progress, 2.0, "time_map"));
  // b is ignored by the other kinds.
  TimeMapSpec linear;
  linear.b_per_s = 99.0;
  EXPECT_TRUE(check_time_map(linear, 2.0, "time_map"));
}

TEST(TimeMapCheck, RejectsBOutsideTheMonotonicRangeNamingTheField) {
  const Status st = check_time_map(quadratic(5.0), 2.0, "time_map");
  ASSERT_FALSE(st);
  EXPECT_EQ(st.error().code, "invalid_field");
  EXPECT_EQ(st.error().field, "time_map.b_per_s");
  EXPECT_EQ(st.error().message,
            "time_map.b_per_s: 5 is outside [0, 2] for duration_s 2 (tau must be monotonic)");

  const Status negative = check_time_map(quadratic(-0.1), 2.0, "spec.time_map");
  ASSERT_FALSE(negative);
  EXPECT_EQ(negative.error().field, "spec.time_map.b_per_s");
  EXPECT_NE(negative.error().message.find("[0, 2]"), std::string::npos);

  const Status nan =
      check_time_map(quadratic(std::numeric_limits<double>::quiet_NaN()), 2.0, "time_map");
  ASSERT_FALSE(nan);
  EXPECT_EQ(nan.error().field, "time_map.b_per_s");
  EXPECT_NE(nan.error().message.find("finite"), std::string::npos);

  EXPECT_FALSE(check_time_map(quadratic(std::numeric_limits<double>::infinity()), 2.0, "m"));
}

TEST(TimeMap, KindNames) {
  EXPECT_STREQ(to_string(TimeMapKind::linear), "linear");
  EXPECT_STREQ(to_string(TimeMapKind::quadratic), "quadratic");
  EXPECT_STREQ(to_string(TimeMapKind::progress), "progress");
}

}  // namespace
}  // namespace bead::engine
