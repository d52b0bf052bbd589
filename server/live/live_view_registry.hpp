// The open WebSocket connections (live views) per user: for the per-user cap, and to close a
// user's connections when their token is revoked (logout, a password change, disabling the
// user), since an open connection is not asked for its token again. Thread-safe.
#pragma once

#include <chrono>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "server/http/ws_connection.hpp"

namespace bead::server {

class LiveViewRegistry {
 public:
  using Clock = std::chrono::steady_clock;

  // Open connections plus reservations not yet used or expired.
  int open_count(const std::string& user);
  // Reserves a place for an upgrade about to be accepted; false when the user has `max` open or
  // reserved. A reservation lasts `handshake_time` unless add() takes it (a handshake that
  // fails leaves it to expire).
  bool reserve(const std::string& user, int max, Clock::time_point now = Clock::now());
  // Registers the connection of its principal, taking one of its reservations; false (and not
  // registered) when that user has `max` open already.
  bool add(const std::shared_ptr<WsConnection>& connection, int max);
  void remove(const WsConnection& connection);
  // Closes the user's connections; only those opened with `token_id` when it is not empty.
  // Returns how many.
  int close_for(const std::string& user, const std::string& token_id);

 private:
  struct Views {
    std::vector<std::weak_ptr<WsConnection>> open;
    std::deque<Clock::time_point> reserved;  // oldest first
  };
  static constexpr std::chrono::seconds handshake_time{30};
  static void prune(Views& views, Clock::time_point now);

  std::mutex mutex_;
  std::map<std::string, Views> by_user_;
};

}  // namespace bead::server
