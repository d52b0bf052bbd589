// Login rate limits (issue 8): failed logins are counted per username and per remote address
// over a sliding window; once either count reaches its limit, further attempts are refused
// without checking the password until the oldest failure in the window has aged out. A
// success clears the username's failures (not the address's: one account cannot launder an
// address's guessing). Thread-safe.
#pragma once

#include <chrono>
#include <cstddef>
#include <deque>
#include <map>
#include <mutex>
#include <string>

namespace bead::server {

struct LoginThrottleConfig {
  std::chrono::seconds window{300};
  std::size_t max_failures_per_user = 5;
  std::size_t max_failures_per_address = 20;
  std::size_t max_tracked_keys = 10'000;  // beyond it, the keys with the oldest failures go
};

class LoginThrottle {
 public:
  using Clock = std::chrono::steady_clock;

  explicit LoginThrottle(LoginThrottleConfig config = {});

  // Whole seconds (at least 1) until an attempt for `username` from `address` may be made;
  // 0 when it may be made now.
  int retry_after_s(const std::string& username, const std::string& address,
                    Clock::time_point now = Clock::now());
  void record_failure(const std::string& username, const std::string& address,
                      Clock::time_point now = Clock::now());
  void record_success(const std::string& username, Clock::time_point now = Clock::now());

  // An attempt checked against the limits and counted as in flight, atomically, so that
  // concurrent attempts cannot all pass a limit that only one more may: 0 when it may go ahead
  // (then call finish_attempt), else the seconds to wait (as retry_after_s; 1 when only
  // attempts in flight fill the limit).
  int begin_attempt(const std::string& username, const std::string& address,
                    Clock::time_point now = Clock::now());
  void finish_attempt(const std::string& username, const std::string& address, bool failed,
                      Clock::time_point now = Clock::now());

  std::size_t tracked_keys() const;

 private:
  using Failures = std::deque<Clock::time_point>;
  void prune(Failures& failures, Clock::time_point now) const;
  int wait_s(std::map<std::string, Failures>& table, const std::string& key, std::size_t limit,
             std::size_t in_flight, Clock::time_point now);
  int wait_locked(const std::string& username, const std::string& address, Clock::time_point now);
  void record_failure_locked(const std::string& username, const std::string& address,
                             Clock::time_point now);
  void add(std::map<std::string, Failures>& table, const std::string& key, std::size_t limit,
           Clock::time_point now);
  void evict(Clock::time_point now);

  const LoginThrottleConfig config_;
  mutable std::mutex mutex_;
  std::map<std::string, Failures> by_user_;
  std::map<std::string, Failures> by_address_;
  std::map<std::string, std::size_t> in_flight_user_;
  std::map<std::string, std::size_t> in_flight_address_;
};

}  // namespace bead::server
