#include "server/login_throttle.hpp"

#include <algorithm>

namespace bead::server {

LoginThrottle::LoginThrottle(LoginThrottleConfig config) : config_(config) {}

void LoginThrottle::prune(Failures& failures, Clock::time_point now) const {
  while (!failures.empty() && now - failures.front() >= config_.window) failures.pop_front();
}

int LoginThrottle::wait_s(std::map<std::string, Failures>& table, const std::string& key,
                          std::size_t limit, Clock::time_point now) {
  const auto it = table.find(key);
  if (it == table.end()) return 0;
  prune(it->second, now);
  if (it->second.empty()) {
    table.erase(it);
    return 0;
  }
  if (it->second.size() < limit) return 0;
  // Allowed again once enough failures have aged out to fall below the limit.
  const auto frees_at = it->second[it->second.size() - limit] + config_.window;
  const auto wait = std::chrono::ceil<std::chrono::seconds>(frees_at - now).count();
  return static_cast<int>(std::max<std::chrono::seconds::rep>(1, wait));
}

int LoginThrottle::retry_after_s(const std::string& username, const std::string& address,
                                 Clock::time_point now) {
  std::lock_guard lock(mutex_);
  return std::max(wait_s(by_user_, username, config_.max_failures_per_user, now),
                  wait_s(by_address_, address, config_.max_failures_per_address, now));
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
