#pragma once

// Accounts, tokens and the audit log (docs/architecture.md "Security"). One AccountStore per
// thread, like db::Store (it owns its connection).
//
// Passwords: Argon2id via libsodium (crypto_pwhash_argon2id_str) at OPSLIMIT_INTERACTIVE /
// MEMLIMIT_INTERACTIVE (2 passes, 64 MiB), 12..1024 bytes. A stored hash made with weaker
// parameters is rehashed at the next successful verify_password. Usernames: 1..64 of
// [a-z0-9._-], starting with a letter or digit. Roles: "admin" | "therapist".
//
// Tokens: 256 random bits (randombytes_buf), given to the client as 64 lowercase hex chars and
// stored only as the SHA-256 (crypto_hash_sha256) of those 64 chars, in hex; each has an idle
// expiry (last use + idle) and an absolute one (creation + absolute), both reckoned with the
// TokenPolicy passed to authenticate_token from the stored created_at and last_used_at (whole
// seconds, so a token may expire up to a second early). A password change or disabling the
// user revokes every token of the user.
//
// Errors: "invalid_field" (field: "username" | "password" | "role" | "limit"), "conflict"
// (username taken), "not_found" (field "username"), "unauthorized" (wrong username or password,
// disabled user — one message for all, so a caller cannot tell which), "output_exists" and
// "cannot_write" (field "password_file", ensure_initial_admin), "crypto_error" (libsodium
// failed: cannot initialise, out of memory for Argon2id), plus the db_* codes.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "db/database.hpp"
#include "engine/core/result.hpp"

namespace bead::db {

inline constexpr std::size_t kMinPasswordBytes = 12;
inline constexpr std::size_t kMaxPasswordBytes = 1024;
inline constexpr std::size_t kMaxUsernameBytes = 64;

struct UserRecord {
  std::int64_t id = 0;
  std::string username;
  std::string role;  // "admin" | "therapist"
  bool disabled = false;
  std::string created_at;
  std::string password_changed_at;
};

struct TokenPolicy {
  int idle_s = 30 * 60;           // expires after this long unused
  int absolute_s = 12 * 60 * 60;  // and this long after login, whatever the use
};

struct IssuedToken {
  std::string token;       // the secret (64 hex chars), shown once
  std::string expires_at;  // the earlier of the idle and absolute expiry, UTC ISO-8601
  UserRecord user;
};

// Strings are stored as given, but made valid UTF-8 (each invalid byte becomes U+FFFD) and cut
// at a character boundary: username at 256 bytes, action at 64, resource at 2048,
// remote_address at 128. So every stored entry can be written out as JSON.
struct AuditEntry {
  std::int64_t id = 0;
  std::string at;  // UTC ISO-8601, set by the store
  std::optional<std::int64_t> user_id;
  std::string username;  // as given (also for failed logins of unknown users)
  std::string action;    // "login", "login_failed", "logout", "read", "create", "update", ...
  std::string resource;  // "/api/patients/3", "user:alice", ...
  std::string remote_address;
  int status = 0;  // the HTTP status answered, 0 when none
};

class AccountStore {
 public:
  static engine::Result<AccountStore> open(const std::string& path,
                                           const OpenOptions& options = {});
  explicit AccountStore(Database database);

  engine::Result<UserRecord> create_user(const std::string& username, const std::string& role,
                                         const std::string& password);
  engine::Result<UserRecord> get_user(const std::string& username);
  // In id order.
  engine::Result<std::vector<UserRecord>> list_users();
  // Revokes the user's tokens.
  engine::Status set_password(const std::string& username, const std::string& password);
  // Revokes the user's tokens. Disabling a disabled user succeeds and changes nothing.
  engine::Status disable_user(const std::string& username);
  engine::Result<std::int64_t> count_users();

  // The user when the password is theirs and they are not disabled; "unauthorized" otherwise
  // (also for an unknown username, after verifying against a dummy hash so the time is the
  // same).
  engine::Result<UserRecord> verify_password(const std::string& username,
                                             const std::string& password);

  // "not_found" (field "user_id") for an unknown user, "unauthorized" for a disabled one. Also
  // deletes the user's tokens that are past the policy's absolute expiry.
  engine::Result<IssuedToken> issue_token(std::int64_t user_id, const TokenPolicy& policy = {});
  // The token's user when it is known, unrevoked, unexpired and the user is enabled; renews the
  // idle expiry (writes at most once a minute per token, more often when idle_s < 120 s).
  // nullopt otherwise (also for a string that is not 64 lowercase hex chars).
  engine::Result<std::optional<UserRecord>> authenticate_token(const std::string& token,
                                                               const TokenPolicy& policy = {});
  // Revoking an unknown or revoked token succeeds and changes nothing.
  engine::Status revoke_token(const std::string& token);

  // Append-only: there is no update or delete (the table's triggers refuse them). "invalid_field"
  // (field "action") for an empty action.
  engine::Status append_audit(const AuditEntry& entry);
  // Newest first, at most `limit` (1..1000, else "invalid_field" field "limit"), ids below
  // `before_id` when given.
  engine::Result<std::vector<AuditEntry>> list_audit(int limit,
                                                     std::optional<std::int64_t> before_id = {});

  // At the first start (no users): creates "admin" with a generated password (24 chars drawn
  // uniformly by randombytes_uniform from a 56-letter unambiguous alphabet, about 139 bits),
  // writes "username: admin\npassword: ...\n" to `password_file` created with mode 0600
  // (O_EXCL: refusing to overwrite an existing file, "output_exists"), synced, and returns the
  // password to print once. The user is committed only after the file is written; the file is
  // removed again when the commit fails. nullopt when users exist already (the file is then not
  // looked at).
  engine::Result<std::optional<std::string>> ensure_initial_admin(const std::string& password_file);

  Database& database();

 private:
  Database database_;
};

}  // namespace bead::db
