// Patient screens ("displays", docs/api.md "Patient screens"): a token that shows one session's
// patient page and nothing else, kept in memory only (a running session does not survive a
// restart either, so there is nothing to persist).
//
// A display is issued for a session, at most `max_per_session` usable at once ("conflict"
// beyond), with
//   - a token: 256 random bits as 64 hex digits after "display_" (so a display token is told
//     from a login token without a lookup), kept only as its SHA-256;
//   - a code: 6 characters of kDisplayCodeAlphabet (no 0 O 1 I L), single use, valid for
//     `code_ttl`; exchanged (exchange()) for a token of its own, which the patient page gets as
//     its cookie. An unknown, used or expired code is one answer: nothing.
// It ends when revoked, when its session ends (end_session()) or `lifetime` after it was issued;
// an ended display's tokens authenticate nothing.
//
// For a WebSocket of a display (or anything else held open on its token) to learn that the
// display has ended, any of:
//   - valid(display_id): false once it has ended, for any reason (the expiry by time included):
//     cheap enough to call from the telemetry pump (one mutex, a map lookup);
//   - generation(): an atomic counter that changes at every revoke and session end (not at the
//     expiry by time, which only valid() sees): poll it, and call valid() when it moved;
//   - set_end_listener(): told (display_id, session_id) after a revoke or a session end.
//
// Thread-safe: every method takes one mutex briefly and never does I/O, so io threads, the work
// pool and the telemetry pump may call it. The listener is called without the mutex held.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "engine/core/result.hpp"
#include "server/http/authenticator.hpp"

namespace bead::server {

inline constexpr std::string_view kDisplayTokenPrefix = "display_";
inline constexpr std::string_view kDisplayCodeAlphabet = "ABCDEFGHJKMNPQRSTUVWXYZ23456789";
inline constexpr std::size_t kDisplayCodeLength = 6;

struct DisplayConfig {
  std::size_t max_per_session = 4;              // usable at once
  std::chrono::seconds code_ttl{10 * 60};       // a code, from its issue
  std::chrono::seconds lifetime{12 * 60 * 60};  // a display, from its issue
  // Ended displays a session's list keeps (the oldest go first); they authenticate nothing.
  std::size_t ended_kept_per_session = 16;
  // The wall clock (tests inject one); empty: std::chrono::system_clock::now.
  std::function<std::chrono::system_clock::time_point()> clock;
};

// What issue() answers: the secrets are given out once and not kept.
struct IssuedDisplay {
  std::string id;
  std::int64_t session_id = 0;
  std::string token;            // "display_" + 64 hex
  std::string code;             // 6 characters of kDisplayCodeAlphabet
  std::string created_at;       // UTC ISO 8601, whole seconds ("2026-12-15T07:10:21Z")
  std::string expires_at;       // the display's end at the latest
  std::string code_expires_at;  // the code's
};

// A code exchanged: a token of its own for the display, and how long it lasts.
struct ExchangedDisplay {
  std::string id;
  std::int64_t session_id = 0;
  std::string token;
  std::string expires_at;
  std::int64_t max_age_s = 0;  // seconds until expires_at (at least 1)
};

// A display as a session's list shows it.
struct DisplayListing {
  std::string id;
  std::int64_t session_id = 0;
  std::string created_at;
  std::string expires_at;
  bool active = false;     // its tokens authenticate (not revoked, not expired, session on)
  bool revoked = false;    // revoked by a user
  bool code_used = false;  // its code has been exchanged
  bool connected = false;  // a connection holds it open (connection_opened/closed)
};

// Who a display token belongs to.
struct DisplayIdentity {
  std::string id;
  std::int64_t session_id = 0;
};

class DisplayRegistry {
 public:
  using Clock = std::chrono::system_clock;

  explicit DisplayRegistry(DisplayConfig config = {});

  // Whether `token` has the form of a display token (not whether it is valid).
  static bool is_display_token(std::string_view token);
  // Whether `code` has the form of a code: kDisplayCodeLength characters of the alphabet, in
  // either case (normalise_code makes it upper case).
  static bool is_code_text(std::string_view code);
  static std::string normalise_code(std::string_view code);

  // A new display of the session; "conflict" when max_per_session of its displays are usable.
  engine::Result<IssuedDisplay> issue(std::int64_t session_id);
  // The display of a usable code, with a new token; the code is used up. nullopt for an
  // unknown, used or expired code, or one whose display has ended.
  std::optional<ExchangedDisplay> exchange(std::string_view code);
  // The display of a token while it is usable; nullopt otherwise.
  std::optional<DisplayIdentity> authenticate(std::string_view token) const;
  // Whether the display is usable (known, not revoked, not expired, its session not ended).
  bool valid(std::string_view display_id) const;
  // Changes at every revoke and session end.
  std::uint64_t generation() const { return generation_.load(std::memory_order_acquire); }

  // The session's displays in the order issued, ended ones too (at most
  // ended_kept_per_session of those).
  std::vector<DisplayListing> list(std::int64_t session_id) const;
  // Ends the display; "not_found" (field display_id) when it is not one of the session's.
  // Revoking an ended display again answers it as it is.
  engine::Result<DisplayListing> revoke(std::int64_t session_id, std::string_view display_id);
  // Ends every display of the session (its session has ended); no-op when it has none.
  void end_session(std::int64_t session_id);

  // A connection on the display's token opened or closed (shown as `connected` in the list).
  void connection_opened(std::string_view display_id);
  void connection_closed(std::string_view display_id);

  using EndListener = std::function<void(const std::string& display_id, std::int64_t session_id)>;
  // Set before the server starts (not thread-safe against the other methods).
  void set_end_listener(EndListener listener) { on_end_ = std::move(listener); }

 private:
  struct Entry {
    std::string id;
    std::int64_t session_id = 0;
    std::vector<std::string> token_hashes;  // SHA-256 hex of the issued and exchanged tokens
    std::string code;                       // "" once used
    Clock::time_point created_at;
    Clock::time_point expires_at;
    Clock::time_point code_expires_at;
    bool revoked = false;
    bool ended = false;  // its session ended
    int connections = 0;
  };
  Clock::time_point now() const;
  bool usable(const Entry& entry, Clock::time_point now) const;
  DisplayListing listing(const Entry& entry, Clock::time_point now) const;
  // Forgets the entry's token hashes and code (it has ended).
  void retire_locked(Entry& entry);
  // Drops what has expired, and a session's ended entries beyond ended_kept_per_session.
  void prune_locked(Clock::time_point now);
  void notify(const std::vector<std::pair<std::string, std::int64_t>>& ended);

  const DisplayConfig config_;
  mutable std::mutex mutex_;
  std::map<std::string, Entry> by_id_;
  std::map<std::int64_t, std::vector<std::string>> by_session_;  // ids in the order issued
  std::unordered_map<std::string, std::string> by_token_hash_;   // -> id
  std::unordered_map<std::string, std::string> by_code_;         // -> id
  std::atomic<std::uint64_t> generation_{0};
  EndListener on_end_;
};

// A display as a Principal: role "display", user "display:<id>", user_id 0, and
// display_session_id / display_id set.
Principal display_principal(const DisplayIdentity& display);

}  // namespace bead::server
