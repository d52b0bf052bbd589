#include "server/auth/login_throttle.hpp"

#include <algorithm>

namespace bead::server {

LoginThrottle::LoginThrottle(LoginThrottleConfig config) : config_(config) {}

void LoginThrottle::prune(Failures& failures, Clock::time_point now) const {
  while (!failures.empty() && now - failures.front() >= config_.window) failures.pop_front();
}

namespace {
std::size_t count_of(const std::map<std::string, std::size_t>& table, const std::string& key) {
  const auto it = table.find(key);
  return it == table.end() ? 0 : it->second;
}
void change(std::map<std::string, std::size_t>& table, const std::string& key, bool up) {
  if (up) {
    ++table[key];
  } else if (auto it = table.find(key); it != table.end() && --it->second == 0) {
    table.erase(it);
  }
}
}  // namespace

int LoginThrottle::wait_s(std::map<std::string, Failures>& table, const std::string& key,
                          std::size_t limit, std::size_t in_flight, Clock::time_point now) {
  const auto it = table.find(key);
  std::size_t failures = 0;
  if (it != table.end()) {
    prune(it->second, now);
    failures = it->second.size();
    if (failures == 0) table.erase(it);
  }
  if (failures + in_flight < limit) return 0;
  if (failures < limit) return 1;  // attempts in flight fill the limit
  // Allowed again once enough failures have aged out to fall below the limit.
  const auto frees_at = it->second[it->second.size() - limit] + config_.window;
  const auto wait = std::chrono::ceil<std::chrono::seconds>(frees_at - now).count();
  return static_cast<int>(std::max<std::chrono::seconds::rep>(1, wait));
}

int LoginThrottle::wait_locked(const std::string& username, const std::string& address,
                               Clock::time_point now) {
  return std::max(wait_s(by_user_, username, config_.max_failures_per_user,
                         count_of(in_flight_user_, username), now),
                  wait_s(by_address_, address, config_.max_failures_per_address,
                         count_of(in_flight_address_, address), now));
}

int LoginThrottle::retry_after_s(const std::string& username, const std::string& address,
                                 Clock::time_point now) {
  std::lock_guard lock(mutex_);
  return wait_locked(username, address, now);
}

int LoginThrottle::begin_attempt(const std::string& username, const std::string& address,
                                 Clock::time_point now) {
  std::lock_guard lock(mutex_);
  const int wait = wait_locked(username, address, now);
  if (wait > 0) return wait;
  change(in_flight_user_, username, true);
  change(in_flight_address_, address, true);
  return 0;
}

void LoginThrottle::finish_attempt(const std::string& username, const std::string& address,
                                   bool failed, Clock::time_point now) {
  std::lock_guard lock(mutex_);
  change(in_flight_user_, username, false);
  change(in_flight_address_, address, false);
  if (failed) {
    record_failure_locked(username, address, now);
  } else {
    by_user_.erase(username);
  }
}

void LoginThrottle::add(std::map<std::string, Failures>& table, const std::string& key,
                        std::size_t limit, Clock::time_point now) {
  auto& failures = table[key];
  prune(failures, now);
  failures.push_back(now);
  // Only the newest `limit` matter for the wait.
  while (failures.size() > limit) failures.pop_front();
}

void LoginThrottle::record_failure(const std::string& username, const std::string& address,
                                   Clock::time_point now) {
  std::lock_guard lock(mutex_);
  record_failure_locked(username, address, now);
}

void LoginThrottle::record_failure_locked(const std::string& username, const std::string& address,
                                          Clock::time_point now) {
  add(by_user_, username, config_.max_failures_per_user, now);
  add(by_address_, address, config_.max_failures_per_address, now);
  if (by_user_.size() + by_address_.size() > config_.max_tracked_keys) evict(now);
}

void LoginThrottle::record_success(const std::string& username, Clock::time_point) {
  std::lock_guard lock(mutex_);
  by_user_.erase(username);
}

void LoginThrottle::evict(Clock::time_point now) {
  for (auto* table : {&by_user_, &by_address_}) {
    for (auto it = table->begin(); it != table->end();) {
      prune(it->second, now);
      it = it->second.empty() ? table->erase(it) : std::next(it);
    }
  }
  // Still too many (a spray of usernames): forget the user keys whose newest failure is oldest;
  // the address limit still holds for the sprayer.
  while (by_user_.size() + by_address_.size() > config_.max_tracked_keys && !by_user_.empty()) {
    auto oldest = std::min_element(
        by_user_.begin(), by_user_.end(),
        [](const auto& a, const auto& b) { return a.second.back() < b.second.back(); });
    by_user_.erase(oldest);
  }
}

std::size_t LoginThrottle::tracked_keys() const {
  std::lock_guard lock(mutex_);
  return by_user_.size() + by_address_.size();
}

}  // namespace bead::server
