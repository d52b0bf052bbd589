#include "server/auth/login_throttle.hpp"

#include <gtest/gtest.h>

#include <string>

namespace bead::server {
namespace {

using Clock = LoginThrottle::Clock;
using std::chrono::seconds;

LoginThrottleConfig small() {
  LoginThrottleConfig c;
  c.window = seconds(60);
  c.max_failures_per_user = 3;
  c.max_failures_per_address = 5;
  return c;
}

TEST(LoginThrottle, AllowsUntilTheUserLimitThenNamesTheWait) {
  LoginThrottle t(small());
  const auto t0 = Clock::time_point{} + seconds(1000);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(t.retry_after_s("ann", "10.0.0.1", t0 + seconds(i)), 0) << i;
    t.record_failure("ann", "10.0.0.1", t0 + seconds(i));
  }
  // The first failure (t0) ages out at t0 + 60 s.
  EXPECT_EQ(t.retry_after_s("ann", "10.0.0.1", t0 + seconds(10)), 50);
  EXPECT_EQ(t.retry_after_s("ann", "10.0.0.9", t0 + seconds(10)), 50) << "per user, any address";
  EXPECT_EQ(t.retry_after_s("bob", "10.0.0.1", t0 + seconds(10)), 0) << "others are not blocked";
  EXPECT_EQ(t.retry_after_s("ann", "10.0.0.1", t0 + seconds(60)), 0);
}

TEST(LoginThrottle, TheAddressLimitCoversEveryUsername) {
  LoginThrottle t(small());
  const auto t0 = Clock::time_point{} + seconds(1000);
  for (int i = 0; i < 5; ++i) t.record_failure("user" + std::to_string(i), "10.0.0.2", t0);
  EXPECT_EQ(t.retry_after_s("someone-else", "10.0.0.2", t0 + seconds(1)), 59);
  EXPECT_EQ(t.retry_after_s("someone-else", "10.0.0.3", t0 + seconds(1)), 0);
}

TEST(LoginThrottle, ASuccessClearsTheUserButNotTheAddress) {
  LoginThrottle t(small());
  const auto t0 = Clock::time_point{} + seconds(1000);
  for (int i = 0; i < 3; ++i) t.record_failure("ann", "10.0.0.1", t0);
  t.record_success("ann", t0);
  EXPECT_EQ(t.retry_after_s("ann", "10.0.0.4", t0), 0);
  for (int i = 0; i < 2; ++i) t.record_failure("bob", "10.0.0.1", t0);
  EXPECT_GT(t.retry_after_s("carl", "10.0.0.1", t0), 0) << "3 + 2 failures from the address";
}

TEST(LoginThrottle, ASprayOfUsernamesStaysBounded) {
  LoginThrottleConfig c = small();
  c.max_tracked_keys = 100;
  c.max_failures_per_address = 1'000'000;
  LoginThrottle t(c);
  const auto t0 = Clock::time_point{} + seconds(1000);
  for (int i = 0; i < 1000; ++i) t.record_failure("u" + std::to_string(i), "10.0.0.5", t0);
  EXPECT_LE(t.tracked_keys(), 100u);
  // The newest are still counted.
  for (int i = 0; i < 2; ++i) t.record_failure("u999", "10.0.0.5", t0);
  EXPECT_GT(t.retry_after_s("u999", "10.0.0.6", t0), 0);
}

}  // namespace
}  // namespace bead::server

namespace bead::server {
namespace {

TEST(LoginThrottle, AttemptsInFlightCountTowardsTheLimit) {
  LoginThrottle t(small());
  const auto t0 = LoginThrottle::Clock::time_point{} + std::chrono::seconds(1000);
  t.record_failure("ann", "10.0.0.1", t0);
  t.record_failure("ann", "10.0.0.1", t0);
  EXPECT_EQ(t.begin_attempt("ann", "10.0.0.1", t0), 0) << "the third may go ahead";
  EXPECT_EQ(t.begin_attempt("ann", "10.0.0.2", t0), 1) << "but not a fourth at the same time";
  t.finish_attempt("ann", "10.0.0.1", true, t0);
  EXPECT_EQ(t.begin_attempt("ann", "10.0.0.2", t0), 60) << "three failures now";
  EXPECT_EQ(t.begin_attempt("bob", "10.0.0.1", t0), 0);
  t.finish_attempt("bob", "10.0.0.1", false, t0);
  EXPECT_EQ(t.begin_attempt("bob", "10.0.0.1", t0), 0) << "a success is not a failure";
}

}  // namespace
}  // namespace bead::server
