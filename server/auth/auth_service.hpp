// Accounts behind the HTTP API (issue 8): logins (rate-limited, with a cap on concurrent
// Argon2id verifies), token checks, logout, user administration and the audit log. Thread-safe:
// token checks and user changes share one AccountStore under a mutex (each a few indexed rows);
// every verifier slot has a connection of its own, so a 0.2 s password check holds no lock
// that a request with a token waits for; the audit log is written by an AuditWriter.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "db/accounts.hpp"
#include "engine/core/result.hpp"
#include "server/auth/audit_writer.hpp"
#include "server/auth/display_registry.hpp"
#include "server/auth/login_throttle.hpp"
#include "server/auth/token_cache.hpp"
#include "server/http/authenticator.hpp"

namespace bead::server {

struct AuthConfig {
  std::string db_path = "data/bead.db";
  db::TokenPolicy tokens;
  LoginThrottleConfig throttle;
  // Password checks at once (each about 0.2 s of CPU and 64 MiB); more are answered 429 at
  // once. Keep it below the io threads so one is always free for other requests.
  int verify_slots = 1;
  // A token checked valid is accepted again for this long without a database read
  // (server/auth/token_cache.hpp); 0: every request reads the database.
  std::chrono::milliseconds token_cache_ttl{1000};
  // Patient screens (server/auth/display_registry.hpp). Their codes' guesses are throttled per
  // remote address with `throttle`'s window and max_failures_per_address.
  DisplayConfig displays;
};

struct LoginGrant {
  db::IssuedToken issued;
  std::string csrf_token;  // what a cookie-authenticated client sends in X-CSRF-Token
};

class AuthService {
 public:
  static engine::Result<std::unique_ptr<AuthService>> open(AuthConfig config);
  ~AuthService();

  // "unauthorized" for a wrong username or password or a disabled account (and the attempt
  // counts against the throttle); "too_many_requests" when throttled or when every verifier is
  // busy, with `retry_after_s` set. Audited as "login" or "login_failed".
  engine::Result<LoginGrant> login(const std::string& username, const std::string& password,
                                   const std::string& remote_address, int& retry_after_s);
  // Revokes the token; audited as "logout".
  engine::Status logout(const std::string& token, const Principal& who,
                        const std::string& remote_address);
  // The token's user; "unauthorized" when the token is unknown, expired, revoked or its user
  // disabled. A display token (DisplayRegistry::is_display_token) is checked in the display
  // registry only: its patient screen (display_principal) while the display is usable.
  engine::Result<Principal> authenticate(const std::string& token);
  // The token's user as remembered from an earlier check in this process (server/auth/token_cache):
  // within the cache's ttl for `current`, within the token idle time for `for_stopping`;
  // nullopt when only the database can tell. Never touches the database. A usable display
  // token's patient screen is always known from memory.
  std::optional<Principal> authenticate_from_memory(const std::string& token,
                                                    Authenticator::Recency recency);
  // Changes the caller's own password after checking the current one (like a login: throttled,
  // through a verifier slot); revokes every token of the user, the caller's included.
  engine::Status change_own_password(const Principal& who, const std::string& current_password,
                                     const std::string& new_password,
                                     const std::string& remote_address, int& retry_after_s);

  // Administration. disable_user refuses ("conflict") to disable the last enabled admin.
  engine::Result<std::vector<db::UserRecord>> list_users();
  engine::Result<db::UserRecord> create_user(const std::string& username, const std::string& role,
                                             const std::string& password);
  engine::Status set_password(const std::string& username, const std::string& password);
  engine::Status disable_user(const std::string& username);

  // Queues an entry (see AuditWriter); never fails the request.
  void audit(const std::optional<Principal>& who, const std::string& action,
             const std::string& resource, const std::string& remote_address, int status);
  // Waits for the queued entries, then reads (db::AccountStore::list_audit).
  engine::Result<std::vector<db::AuditEntry>> list_audit(int limit,
                                                         std::optional<std::int64_t> before_id);

  const db::TokenPolicy& token_policy() const { return config_.tokens; }

  // The patient screens of this process (server/auth/display_registry.hpp).
  DisplayRegistry& displays() { return displays_; }
  // A display's code exchanged for a token of its own (DisplayRegistry::exchange), checked
  // like a login against guessing: the failures of a remote address count (LoginThrottle, the
  // address as both keys) and once max_failures_per_address of them fall within the window,
  // "too_many_requests" with `retry_after_s` without looking at the code. An unknown, used or
  // expired code is "not_found" (field code), one answer for all three; so is a display whose
  // session has ended: `session_open(session_id)` says whether it has not (false: the
  // session's displays end). Audited as "display_exchange" (resource
  // /api/sessions/<id>/displays/<display id>, by "display:<display id>") or
  // "display_exchange_failed" (resource /api/displays/exchange).
  engine::Result<ExchangedDisplay> exchange_display_code(
      const std::string& code, const std::string& remote_address,
      const std::function<bool(std::int64_t session_id)>& session_open, int& retry_after_s);

  // Told after tokens are revoked: (user, token_id) after a logout, (user, "") when every token
  // of the user goes (a password change, disabling). Set before the server starts.
  using RevocationListener = std::function<void(const std::string& user, const std::string& id)>;
  void set_revocation_listener(RevocationListener listener) { on_revoked_ = std::move(listener); }

 private:
  AuthService(AuthConfig config, db::AccountStore store,
              std::vector<std::unique_ptr<db::AccountStore>> verifiers,
              std::unique_ptr<AuditWriter> audit);
  // Checks a password through a free verifier slot, counting failures in the throttle.
  engine::Result<db::UserRecord> verify(const std::string& username, const std::string& password,
                                        const std::string& remote_address, int& retry_after_s);

  const AuthConfig config_;
  LoginThrottle throttle_;
  std::mutex store_mutex_;
  db::AccountStore store_;
  std::mutex verifiers_mutex_;
  std::vector<std::unique_ptr<db::AccountStore>> idle_verifiers_;
  std::unique_ptr<AuditWriter> audit_;
  TokenCache token_cache_;
  RevocationListener on_revoked_;
  DisplayRegistry displays_;
  LoginThrottle display_code_throttle_;
};

// The CSRF token that goes with a login token: hex SHA-256 of a fixed label and the token.
// Only someone who can read the login token (never a cross-site page: the cookie is HttpOnly)
// can compute it.
std::string csrf_token_for(const std::string& token);
// A name for a login token that reveals nothing of it (Principal::token_id).
std::string token_id_for(const std::string& token);

}  // namespace bead::server
