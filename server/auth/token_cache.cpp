#include "server/auth/token_cache.hpp"

namespace bead::server {

std::optional<Principal> TokenCache::find(const std::string& token, Clock::time_point now) {
  if (ttl_.count() <= 0) return std::nullopt;
  std::lock_guard lock(mutex_);
  const auto it = entries_.find(token);
  if (it == entries_.end()) return std::nullopt;
  if (now - it->second.checked_at >= ttl_) return std::nullopt;  // kept for find_recent
  return it->second.principal;
}

std::optional<Principal> TokenCache::find_recent(const std::string& token, Clock::time_point now,
                                                 std::chrono::milliseconds max_age) {
  if (ttl_.count() <= 0) return std::nullopt;
  std::lock_guard lock(mutex_);
  const auto it = entries_.find(token);
  if (it == entries_.end() || now - it->second.checked_at >= max_age) return std::nullopt;
  return it->second.principal;
}

std::uint64_t TokenCache::generation() const {
  std::lock_guard lock(mutex_);
  return generation_;
}

void TokenCache::put(const std::string& token, const Principal& principal, std::uint64_t generation,
                     Clock::time_point now) {
  if (ttl_.count() <= 0) return;
  std::lock_guard lock(mutex_);
  if (generation != generation_) return;  // something was revoked while this was checked
  if (entries_.size() >= max_entries_) entries_.clear();
  entries_[token] = Entry{principal, now};
}

void TokenCache::forget_token(const std::string& token) {
  std::lock_guard lock(mutex_);
  ++generation_;
  entries_.erase(token);
}

void TokenCache::forget_user(const std::string& username) {
  std::lock_guard lock(mutex_);
  ++generation_;
  std::erase_if(entries_, [&](const auto& e) { return e.second.principal.user == username; });
}

}  // namespace bead::server
