#include "db/accounts.hpp"

#include <fcntl.h>
#include <sodium.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <chrono>
#include <filesystem>
#include <string_view>
#include <system_error>
#include <utility>

#include "db/clock.hpp"
#include "db/statement.hpp"
#include "db/transaction.hpp"

namespace bead::db {

using engine::Error;
using engine::Result;
using engine::Status;

namespace {

using Clock = std::chrono::system_clock;
using Seconds = std::chrono::seconds;

constexpr std::array<std::string_view, 2> kRoles = {"admin", "therapist"};
constexpr std::string_view kInitialAdmin = "admin";
constexpr std::size_t kTokenBytes = 32;  // 256 bits
constexpr std::size_t kTokenHexChars = 2 * kTokenBytes;
constexpr std::size_t kGeneratedPasswordChars = 24;
// No 0/O, 1/l/I: read off a screen or a file and typed in again.
constexpr std::string_view kPasswordAlphabet =
    "abcdefghijkmnpqrstuvwxyzABCDEFGHJKLMNPQRSTUVWXYZ23456789";
constexpr int kRenewIntervalS = 60;

// Audit strings are cut to these many bytes (at a character boundary).
constexpr std::size_t kAuditUsernameBytes = 256;
constexpr std::size_t kAuditActionBytes = 64;
constexpr std::size_t kAuditResourceBytes = 2048;
constexpr std::size_t kAuditAddressBytes = 128;
constexpr int kMaxAuditPage = 1000;

constexpr std::string_view kUserColumns =
    "SELECT id, username, role, disabled, created_at, password_changed_at FROM users";

Error unauthorized() {
  return Error{engine::ErrorCode::unauthorized,
               "wrong username or password, or the account is disabled", ""};
}

Error user_not_found(const std::string& username) {
  return Error{engine::ErrorCode::not_found, "user '" + username + "' does not exist", "username"};
}

Error crypto_error(std::string message) {
  return Error{engine::ErrorCode::crypto_error, std::move(message), ""};
}

Error errno_error(engine::ErrorCode code, const std::string& what, int err, std::string field) {
  return Error{std::move(code),
               what + ": " + std::error_code(err, std::generic_category()).message(),
               std::move(field)};
}

Status ensure_sodium() {
  static const int rc = sodium_init();  // thread-safe once; 1 when already initialised
  if (rc < 0) return crypto_error("cannot initialise libsodium (sodium_init failed)");
  return engine::Ok{};
}

Status check_username(const std::string& username) {
  if (username.empty() || username.size() > kMaxUsernameBytes) {
    return engine::invalid("username", "username must be 1 to 64 characters long");
  }
  const auto allowed = [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '.' || c == '_' || c == '-';
  };
  if (!std::all_of(username.begin(), username.end(), allowed)) {
    return engine::invalid("username",
                           "username may only contain lowercase letters a-z, digits 0-9, '.', "
                           "'_' and '-'");
  }
  const char first = username.front();
  if (!((first >= 'a' && first <= 'z') || (first >= '0' && first <= '9'))) {
    return engine::invalid("username", "username must start with a lowercase letter or a digit");
  }
  return engine::Ok{};
}

Status check_role(const std::string& role) {
  if (std::find(kRoles.begin(), kRoles.end(), role) == kRoles.end()) {
    return engine::invalid("role", "role must be \"admin\" or \"therapist\"");
  }
  return engine::Ok{};
}

Status check_password(const std::string& password) {
  if (password.size() < kMinPasswordBytes || password.size() > kMaxPasswordBytes) {
    return engine::invalid("password", "password must be " + std::to_string(kMinPasswordBytes) +
                                           " to " + std::to_string(kMaxPasswordBytes) +
                                           " bytes long (got " + std::to_string(password.size()) +
                                           ")");
  }
  return engine::Ok{};
}

Result<std::string> hash_password(const std::string& password) {
  auto ready = ensure_sodium();
  if (!ready) return ready.error();
  std::array<char, crypto_pwhash_argon2id_STRBYTES> out{};
  if (crypto_pwhash_argon2id_str(out.data(), password.data(), password.size(),
                                 crypto_pwhash_argon2id_OPSLIMIT_INTERACTIVE,
                                 crypto_pwhash_argon2id_MEMLIMIT_INTERACTIVE) != 0) {
    return crypto_error("cannot hash the password with Argon2id (out of memory? it needs " +
                        std::to_string(crypto_pwhash_argon2id_MEMLIMIT_INTERACTIVE >> 20) +
                        " MiB)");
  }
  return std::string(out.data());
}

bool password_matches(const std::string& hash, const std::string& password) {
  return crypto_pwhash_argon2id_str_verify(hash.c_str(), password.data(), password.size()) == 0;
}

// A hash of a random password with the same parameters, to verify unknown usernames against
// (so they take as long as known ones). Made once per process, at the first use.
const std::string& dummy_hash() {
  static const std::string hash = [] {
    std::array<unsigned char, 16> random{};
    randombytes_buf(random.data(), random.size());
    auto made =
        hash_password(std::string(reinterpret_cast<const char*>(random.data()), random.size()) +
                      "-bead-dummy-password");
    // Without memory for Argon2id nothing verifies anyway.
    return made ? *made : std::string();
  }();
  return hash;
}

std::string to_hex(const unsigned char* bytes, std::size_t n) {
  std::string hex(2 * n + 1, '\0');
  sodium_bin2hex(hex.data(), hex.size(), bytes, n);
  hex.pop_back();  // the terminating NUL
  return hex;
}

std::string sha256_hex(std::string_view text) {
  std::array<unsigned char, crypto_hash_sha256_BYTES> digest{};
  crypto_hash_sha256(digest.data(), reinterpret_cast<const unsigned char*>(text.data()),
                     text.size());
  return to_hex(digest.data(), digest.size());
}

bool is_token_text(const std::string& token) {
  return token.size() == kTokenHexChars && std::all_of(token.begin(), token.end(), [](char c) {
           return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f');
         });
}

// Whole seconds, as the timestamps are stored.
Clock::time_point now_s() {
  return std::chrono::floor<Seconds>(Clock::now());
}

std::string iso(Clock::time_point t) {
  return format_utc_iso8601(t);
}

// `text` as valid UTF-8 (an invalid byte becomes U+FFFD), cut at a character boundary so that
// it is at most `max_bytes` long.
std::string clean_utf8(std::string_view text, std::size_t max_bytes) {
  static constexpr std::string_view kReplacement = "\xEF\xBF\xBD";
  std::string out;
  out.reserve(std::min(text.size(), max_bytes));
  std::size_t i = 0;
  while (i < text.size()) {
    const auto byte = [&](std::size_t k) { return static_cast<unsigned char>(text[i + k]); };
    const unsigned char c = byte(0);
    std::size_t n = 0;
    if (c < 0x80) {
      n = 1;
    } else if (c >= 0xC2 && c <= 0xDF) {
      n = 2;
    } else if (c >= 0xE0 && c <= 0xEF) {
      n = 3;
    } else if (c >= 0xF0 && c <= 0xF4) {
      n = 4;
    }
    bool ok = n > 0 && i + n <= text.size();
    for (std::size_t k = 1; ok && k < n; ++k) ok = (byte(k) & 0xC0) == 0x80;
    // No overlong forms, no surrogates, nothing above U+10FFFF.
    if (ok && c == 0xE0) ok = byte(1) >= 0xA0;
    if (ok && c == 0xED) ok = byte(1) <= 0x9F;
    if (ok && c == 0xF0) ok = byte(1) >= 0x90;
    if (ok && c == 0xF4) ok = byte(1) <= 0x8F;
    const std::string_view piece = ok ? text.substr(i, n) : kReplacement;
    if (out.size() + piece.size() > max_bytes) break;
    out += piece;
    i += ok ? n : 1;
  }
  return out;
}

UserRecord read_user(const Statement& stmt, int first = 0) {
  UserRecord u;
  u.id = stmt.column_int64(first + 0);
  u.username = stmt.column_text(first + 1);
  u.role = stmt.column_text(first + 2);
  u.disabled = stmt.column_int64(first + 3) != 0;
  u.created_at = stmt.column_text(first + 4);
  u.password_changed_at = stmt.column_text(first + 5);
  return u;
}

// The user the query (kUserColumns + `where`, one parameter bound by `bind`) finds, if any.
template <class Bind>
Result<std::optional<UserRecord>> find_user(Connection& db, std::string_view where, Bind bind) {
  auto stmt = db.prepare(std::string(kUserColumns) + " WHERE " + std::string(where));
  if (!stmt) return stmt.error();
  bind(*stmt);
  auto row = stmt->step();
  if (!row) return row.error();
  if (!*row) return std::optional<UserRecord>{};
  return std::optional<UserRecord>{read_user(*stmt)};
}

Result<std::optional<UserRecord>> find_user_by_name(Connection& db, const std::string& username) {
  return find_user(db, "username = ?1", [&](Statement& s) { s.bind_text(1, username); });
}

Result<std::optional<UserRecord>> find_user_by_id(Connection& db, std::int64_t id) {
  return find_user(db, "id = ?1", [&](Statement& s) { s.bind_int64(1, id); });
}

// Revokes every live token of the user (inside the caller's transaction).
Status revoke_user_tokens(Connection& db, std::int64_t user_id, const std::string& at) {
  auto stmt = db.prepare(
      "UPDATE auth_tokens SET revoked_at = ?2 WHERE user_id = ?1 AND revoked_at IS NULL");
  if (!stmt) return stmt.error();
  stmt->bind_int64(1, user_id);
  stmt->bind_text(2, at);
  return stmt->run();
}

Result<std::int64_t> insert_user(Connection& db, const std::string& username,
                                 const std::string& role, const std::string& hash,
                                 const std::string& at) {
  auto stmt = db.prepare(
      "INSERT INTO users (username, role, password_hash, disabled, created_at, "
      "password_changed_at) VALUES (?1, ?2, ?3, 0, ?4, ?4)");
  if (!stmt) return stmt.error();
  stmt->bind_text(1, username);
  stmt->bind_text(2, role);
  stmt->bind_text(3, hash);
  stmt->bind_text(4, at);
  auto status = stmt->run();
  if (!status) return status.error();
  return db.last_insert_rowid();
}

std::string generate_password() {
  std::string password;
  password.reserve(kGeneratedPasswordChars);
  for (std::size_t i = 0; i < kGeneratedPasswordChars; ++i) {
    password += kPasswordAlphabet[randombytes_uniform(
        static_cast<std::uint32_t>(kPasswordAlphabet.size()))];
  }
  return password;
}

// Creates `path` with mode 0600, refusing an existing file, writes `content` and syncs it (and
// its directory). Removes the file again when any step fails.
Status write_private_file(const std::string& path, const std::string& content) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0600);
  if (fd < 0) {
    const int err = errno;
    if (err == EEXIST) {
      return Error{engine::ErrorCode::output_exists,
                   "'" + path +
                       "' exists already, but the database has no users: it may hold the "
                       "password of an earlier first start. It was left unchanged; move it away "
                       "or remove it, then start again",
                   "password_file"};
    }
    return errno_error(engine::ErrorCode::cannot_write, "cannot create '" + path + "'", err,
                       "password_file");
  }
  const auto fail = [&](const std::string& what) {
    const int err = errno;
    ::close(fd);
    ::unlink(path.c_str());
    return errno_error(engine::ErrorCode::cannot_write, what + " '" + path + "'", err,
                       "password_file");
  };
  // The umask may only have narrowed 0600; make it exactly that.
  if (::fchmod(fd, S_IRUSR | S_IWUSR) != 0) return fail("cannot set the mode of");
  std::size_t written = 0;
  while (written < content.size()) {
    const ssize_t n = ::write(fd, content.data() + written, content.size() - written);
    if (n < 0) {
      if (errno == EINTR) continue;
      return fail("cannot write");
    }
    written += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0) return fail("cannot sync");
  if (::close(fd) != 0) {
    const int err = errno;
    ::unlink(path.c_str());
    return errno_error(engine::ErrorCode::cannot_write, "cannot write '" + path + "'", err,
                       "password_file");
  }
  // The directory entry too (best effort: some file systems refuse fsync on directories).
  std::filesystem::path dir = std::filesystem::path(path).parent_path();
  if (dir.empty()) dir = ".";
  const int dir_fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir_fd >= 0) {
    (void)::fsync(dir_fd);
    ::close(dir_fd);
  }
  return engine::Ok{};
}

}  // namespace

Result<AccountStore> AccountStore::open(const std::string& path, const OpenOptions& options) {
  auto ready = ensure_sodium();
  if (!ready) return ready.error();
  auto database = Database::open(path, options);
  if (!database) return database.error();
  return AccountStore(std::move(database.value()));
}

AccountStore::AccountStore(Database database) : database_(std::move(database)) {
  (void)ensure_sodium();  // hashing reports a failure
}

Database& AccountStore::database() {
  return database_;
}

// ---- users --------------------------------------------------------------------------------

Result<UserRecord> AccountStore::create_user(const std::string& username, const std::string& role,
                                             const std::string& password) {
  if (auto s = check_username(username); !s) return s.error();
  if (auto s = check_role(role); !s) return s.error();
  if (auto s = check_password(password); !s) return s.error();
  auto hash = hash_password(password);  // before taking the write lock: it takes a while
  if (!hash) return hash.error();

  auto& db = database_.connection();
  auto tx = Transaction::begin(db);
  if (!tx) return tx.error();
  auto existing = find_user_by_name(db, username);
  if (!existing) return existing.error();
  if (*existing) {
    return Error{engine::ErrorCode::conflict, "user '" + username + "' exists already", "username"};
  }
  UserRecord user;
  user.username = username;
  user.role = role;
  user.created_at = utc_now_iso8601();
  user.password_changed_at = user.created_at;
  auto id = insert_user(db, username, role, *hash, user.created_at);
  if (!id) return id.error();
  user.id = *id;
  auto committed = tx->commit();
  if (!committed) return committed.error();
  return user;
}

Result<UserRecord> AccountStore::get_user(const std::string& username) {
  auto user = find_user_by_name(database_.connection(), username);
  if (!user) return user.error();
  if (!*user) return user_not_found(username);
  return std::move(**user);
}

Result<std::vector<UserRecord>> AccountStore::list_users() {
  auto stmt = database_.connection().prepare(std::string(kUserColumns) + " ORDER BY id");
  if (!stmt) return stmt.error();
  std::vector<UserRecord> users;
  for (;;) {
    auto row = stmt->step();
    if (!row) return row.error();
    if (!*row) break;
    users.push_back(read_user(*stmt));
  }
  return users;
}

Result<std::int64_t> AccountStore::count_users() {
  return database_.connection().query_int64("SELECT count(*) FROM users");
}

Status AccountStore::set_password(const std::string& username, const std::string& password) {
  if (auto s = check_password(password); !s) return s.error();
  auto hash = hash_password(password);
  if (!hash) return hash.error();

  auto& db = database_.connection();
  auto tx = Transaction::begin(db);
  if (!tx) return tx.error();
  auto user = find_user_by_name(db, username);
  if (!user) return user.error();
  if (!*user) return user_not_found(username);
  const std::string now = utc_now_iso8601();
  {
    auto stmt =
        db.prepare("UPDATE users SET password_hash = ?2, password_changed_at = ?3 WHERE id = ?1");
    if (!stmt) return stmt.error();
    stmt->bind_int64(1, (*user)->id);
    stmt->bind_text(2, *hash);
    stmt->bind_text(3, now);
    if (auto s = stmt->run(); !s) return s.error();
  }
  if (auto s = revoke_user_tokens(db, (*user)->id, now); !s) return s.error();
  return tx->commit();
}

Status AccountStore::disable_user(const std::string& username) {
  auto& db = database_.connection();
  auto tx = Transaction::begin(db);
  if (!tx) return tx.error();
  auto user = find_user_by_name(db, username);
  if (!user) return user.error();
  if (!*user) return user_not_found(username);
  {
    auto stmt = db.prepare("UPDATE users SET disabled = 1 WHERE id = ?1");
    if (!stmt) return stmt.error();
    stmt->bind_int64(1, (*user)->id);
    if (auto s = stmt->run(); !s) return s.error();
  }
  if (auto s = revoke_user_tokens(db, (*user)->id, utc_now_iso8601()); !s) return s.error();
  return tx->commit();
}

Result<UserRecord> AccountStore::verify_password(const std::string& username,
                                                 const std::string& password) {
  if (auto ready = ensure_sodium(); !ready) return ready.error();
  auto& db = database_.connection();
  std::optional<UserRecord> user;
  std::string hash;
  {
    auto stmt = db.prepare(
        "SELECT id, username, role, disabled, created_at, password_changed_at, password_hash "
        "FROM users WHERE username = ?1");
    if (!stmt) return stmt.error();
    stmt->bind_text(1, username);
    auto row = stmt->step();
    if (!row) return row.error();
    if (*row) {
      user = read_user(*stmt);
      hash = stmt->column_text(6);
    }
  }
  if (!user) {
    (void)password_matches(dummy_hash(), password);  // the same work as for a known user
    return unauthorized();
  }
  if (!password_matches(hash, password) || user->disabled) return unauthorized();

  // Stored with weaker parameters than this build's: store a fresh hash (best effort; the
  // login succeeds either way).
  if (crypto_pwhash_argon2id_str_needs_rehash(hash.c_str(),
                                              crypto_pwhash_argon2id_OPSLIMIT_INTERACTIVE,
                                              crypto_pwhash_argon2id_MEMLIMIT_INTERACTIVE) != 0) {
    if (auto fresh = hash_password(password)) {
      auto stmt = db.prepare("UPDATE users SET password_hash = ?2 WHERE id = ?1");
      if (stmt) {
        stmt->bind_int64(1, user->id);
        stmt->bind_text(2, *fresh);
        (void)stmt->run();
      }
    }
  }
  return std::move(*user);
}

// ---- tokens -------------------------------------------------------------------------------

Result<IssuedToken> AccountStore::issue_token(std::int64_t user_id, const TokenPolicy& policy) {
  if (auto ready = ensure_sodium(); !ready) return ready.error();
  auto& db = database_.connection();
  auto tx = Transaction::begin(db);
  if (!tx) return tx.error();
  auto user = find_user_by_id(db, user_id);
  if (!user) return user.error();
  if (!*user) {
    return Error{engine::ErrorCode::not_found,
                 "user " + std::to_string(user_id) + " does not exist", "user_id"};
  }
  if ((*user)->disabled) return unauthorized();

  std::array<unsigned char, kTokenBytes> secret{};
  randombytes_buf(secret.data(), secret.size());
  IssuedToken issued;
  issued.token = to_hex(secret.data(), secret.size());
  sodium_memzero(secret.data(), secret.size());
  const auto now = now_s();
  const std::string created = iso(now);
  {
    // Tokens of this user past the absolute expiry are of no further use.
    auto purge = db.prepare("DELETE FROM auth_tokens WHERE user_id = ?1 AND created_at <= ?2");
    if (!purge) return purge.error();
    purge->bind_int64(1, user_id);
    purge->bind_text(2, iso(now - Seconds(policy.absolute_s)));
    if (auto s = purge->run(); !s) return s.error();
  }
  {
    auto stmt = db.prepare(
        "INSERT INTO auth_tokens (token_hash, user_id, created_at, last_used_at) "
        "VALUES (?1, ?2, ?3, ?3)");
    if (!stmt) return stmt.error();
    stmt->bind_text(1, sha256_hex(issued.token));
    stmt->bind_int64(2, user_id);
    stmt->bind_text(3, created);
    if (auto s = stmt->run(); !s) return s.error();
  }
  if (auto s = tx->commit(); !s) return s.error();
  issued.expires_at = iso(now + Seconds(std::min(policy.idle_s, policy.absolute_s)));
  issued.user = std::move(**user);
  return issued;
}

Result<std::optional<UserRecord>> AccountStore::authenticate_token(const std::string& token,
                                                                   const TokenPolicy& policy) {
  if (!is_token_text(token)) return std::optional<UserRecord>{};
  if (auto ready = ensure_sodium(); !ready) return ready.error();
  auto& db = database_.connection();
  const std::string token_hash = sha256_hex(token);
  UserRecord user;
  std::string created_at;
  std::string last_used_at;
  {
    auto stmt = db.prepare(
        "SELECT u.id, u.username, u.role, u.disabled, u.created_at, u.password_changed_at, "
        "t.created_at, t.last_used_at FROM auth_tokens t JOIN users u ON u.id = t.user_id "
        "WHERE t.token_hash = ?1 AND t.revoked_at IS NULL");
    if (!stmt) return stmt.error();
    stmt->bind_text(1, token_hash);
    auto row = stmt->step();
    if (!row) return row.error();
    if (!*row) return std::optional<UserRecord>{};
    user = read_user(*stmt);
    created_at = stmt->column_text(6);
    last_used_at = stmt->column_text(7);
  }
  const auto now = now_s();
  // ISO-8601 UTC strings of whole seconds compare as the times they name.
  const bool expired = created_at <= iso(now - Seconds(policy.absolute_s)) ||
                       last_used_at <= iso(now - Seconds(policy.idle_s));
  if (expired || user.disabled) return std::optional<UserRecord>{};

  const int renew_s = std::min(kRenewIntervalS, policy.idle_s / 2);
  if (last_used_at <= iso(now - Seconds(renew_s))) {
    // Best effort: a busy database only postpones the renewal to a later request.
    auto stmt = db.prepare(
        "UPDATE auth_tokens SET last_used_at = ?2 WHERE token_hash = ?1 AND revoked_at IS NULL");
    if (stmt) {
      stmt->bind_text(1, token_hash);
      stmt->bind_text(2, iso(now));
      (void)stmt->run();
    }
  }
  return std::optional<UserRecord>{std::move(user)};
}

Status AccountStore::revoke_token(const std::string& token) {
  if (!is_token_text(token)) return engine::Ok{};
  if (auto ready = ensure_sodium(); !ready) return ready.error();
  auto stmt = database_.connection().prepare(
      "UPDATE auth_tokens SET revoked_at = ?2 WHERE token_hash = ?1 AND revoked_at IS NULL");
  if (!stmt) return stmt.error();
  stmt->bind_text(1, sha256_hex(token));
  stmt->bind_text(2, utc_now_iso8601());
  return stmt->run();
}

// ---- audit log ----------------------------------------------------------------------------

Status AccountStore::append_audit(const AuditEntry& entry) {
  const std::string action = clean_utf8(entry.action, kAuditActionBytes);
  if (action.empty()) return engine::invalid("action", "an audit entry needs an action");
  auto stmt = database_.connection().prepare(
      "INSERT INTO audit_log (at, user_id, username, action, resource, remote_address, status) "
      "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7)");
  if (!stmt) return stmt.error();
  stmt->bind_text(1, utc_now_iso8601());
  stmt->bind_optional_int64(2, entry.user_id);
  stmt->bind_text(3, clean_utf8(entry.username, kAuditUsernameBytes));
  stmt->bind_text(4, action);
  stmt->bind_text(5, clean_utf8(entry.resource, kAuditResourceBytes));
  stmt->bind_text(6, clean_utf8(entry.remote_address, kAuditAddressBytes));
  stmt->bind_int64(7, entry.status);
  return stmt->run();
}

Result<std::vector<AuditEntry>> AccountStore::list_audit(int limit,
                                                         std::optional<std::int64_t> before_id) {
  if (limit < 1 || limit > kMaxAuditPage) {
    return engine::invalid("limit",
                           "limit must be an integer from 1 to " + std::to_string(kMaxAuditPage));
  }
  const std::string columns =
      "SELECT id, at, user_id, username, action, resource, remote_address, status FROM audit_log";
  auto stmt = database_.connection().prepare(columns + (before_id ? " WHERE id < ?2" : "") +
                                             " ORDER BY id DESC LIMIT ?1");
  if (!stmt) return stmt.error();
  stmt->bind_int64(1, limit);
  if (before_id) stmt->bind_int64(2, *before_id);
  std::vector<AuditEntry> entries;
  for (;;) {
    auto row = stmt->step();
    if (!row) return row.error();
    if (!*row) break;
    AuditEntry e;
    e.id = stmt->column_int64(0);
    e.at = stmt->column_text(1);
    e.user_id = stmt->column_optional_int64(2);
    e.username = stmt->column_text(3);
    e.action = stmt->column_text(4);
    e.resource = stmt->column_text(5);
    e.remote_address = stmt->column_text(6);
    e.status = static_cast<int>(stmt->column_int64(7));
    entries.push_back(std::move(e));
  }
  return entries;
}

// ---- first start --------------------------------------------------------------------------

Result<std::optional<std::string>> AccountStore::ensure_initial_admin(
    const std::string& password_file) {
  auto& db = database_.connection();
  auto users = count_users();  // the usual case, without hashing or taking the write lock
  if (!users) return users.error();
  if (*users > 0) return std::optional<std::string>{};

  if (auto ready = ensure_sodium(); !ready) return ready.error();
  std::string password = generate_password();
  auto hash = hash_password(password);
  if (!hash) return hash.error();

  auto tx = Transaction::begin(db);
  if (!tx) return tx.error();
  users = count_users();  // another process may have been first meanwhile
  if (!users) return users.error();
  if (*users > 0) return std::optional<std::string>{};
  auto id = insert_user(db, std::string(kInitialAdmin), "admin", *hash, utc_now_iso8601());
  if (!id) return id.error();
  const std::string content =
      "username: " + std::string(kInitialAdmin) + "\npassword: " + password + "\n";
  if (auto written = write_private_file(password_file, content); !written) return written.error();
  if (auto committed = tx->commit(); !committed) {
    ::unlink(password_file.c_str());
    return committed.error();
  }
  return std::optional<std::string>{std::move(password)};
}

}  // namespace bead::db
