// A short-lived memory of tokens that were valid (issue 10): within `ttl` of a successful check
// a token is accepted again without a database read, so a busy API does not query SQLite under
// the accounts' mutex for every request. Revocation still acts at once for this process:
// logout forgets the token, a password change or disabling forgets every token of the user,
// and a check that was under way while something was forgotten is not remembered (the
// generation changed meanwhile). A token revoked by another process (`bead user passwd` or
// `disable` beside a running server) is refused at the latest `ttl` later. Thread-safe.
#pragma once

#include <chrono>
#include <cstdint>
#include <mutex>
#include <optional>
#include <string>
#include <unordered_map>

#include "server/http/authenticator.hpp"

namespace bead::server {

class TokenCache {
 public:
  using Clock = std::chrono::steady_clock;

  // ttl 0: remember nothing.
  explicit TokenCache(std::chrono::milliseconds ttl = std::chrono::milliseconds(1000),
                      std::size_t max_entries = 10'000)
      : ttl_(ttl), max_entries_(max_entries) {}

  std::optional<Principal> find(const std::string& token, Clock::time_point now);
  // A token checked within `max_age` (whatever the ttl) and not forgotten since: for stop and
  // E-STOP, which must not wait for the database (server/http/authenticator.hpp).
  std::optional<Principal> find_recent(const std::string& token, Clock::time_point now,
                                       std::chrono::milliseconds max_age);
  // Take before the database check; pass it to put() after it.
  std::uint64_t generation() const;
  void put(const std::string& token, const Principal& principal, std::uint64_t generation,
           Clock::time_point now);
  void forget_token(const std::string& token);
  void forget_user(const std::string& username);

 private:
  struct Entry {
    Principal principal;
    Clock::time_point checked_at;
  };
  const std::chrono::milliseconds ttl_;
  const std::size_t max_entries_;
  mutable std::mutex mutex_;
  std::unordered_map<std::string, Entry> entries_;
  std::uint64_t generation_ = 0;
};

}  // namespace bead::server
