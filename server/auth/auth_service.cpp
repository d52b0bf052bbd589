#include "server/auth/auth_service.hpp"

#include <sodium.h>

#include <algorithm>
#include <utility>

namespace bead::server {

using engine::Error;
using engine::Result;
using engine::Status;

namespace {

Error throttled(int retry_after_s) {
  return Error{engine::ErrorCode::too_many_requests,
               "too many failed logins; try again in " + std::to_string(retry_after_s) + " s", ""};
}

std::string code_lifetime_text(std::chrono::seconds ttl) {
  const auto s = ttl.count();
  return s % 60 == 0 ? std::to_string(s / 60) + " minutes" : std::to_string(s) + " s";
}

Principal principal_of(const db::UserRecord& user) {
  return Principal{user.username, user.role, user.id, ""};
}

}  // namespace

namespace {
std::string labelled_sha256(std::string_view label, const std::string& token) {
  const std::string input = std::string(label) + token;
  unsigned char digest[crypto_hash_sha256_BYTES];
  crypto_hash_sha256(digest, reinterpret_cast<const unsigned char*>(input.data()), input.size());
  char hex[2 * crypto_hash_sha256_BYTES + 1];
  sodium_bin2hex(hex, sizeof hex, digest, sizeof digest);
  return std::string(hex);
}
}  // namespace

std::string csrf_token_for(const std::string& token) {
  return labelled_sha256("bead-csrf:", token);
}

std::string token_id_for(const std::string& token) {
  return labelled_sha256("bead-token-id:", token);
}

Result<std::unique_ptr<AuthService>> AuthService::open(AuthConfig config) {
  if (sodium_init() < 0)
    return Error{engine::ErrorCode::crypto_error, "libsodium cannot be initialised", ""};
  auto store = db::AccountStore::open(config.db_path);
  if (!store) return store.error();
  std::vector<std::unique_ptr<db::AccountStore>> verifiers;
  for (int i = 0; i < std::max(1, config.verify_slots); ++i) {
    auto verifier = db::AccountStore::open(config.db_path);
    if (!verifier) return verifier.error();
    verifiers.push_back(std::make_unique<db::AccountStore>(std::move(*verifier)));
  }
  auto audit_store = db::AccountStore::open(config.db_path);
  if (!audit_store) return audit_store.error();
  auto audit = std::make_unique<AuditWriter>(std::move(*audit_store));
  return std::unique_ptr<AuthService>(new AuthService(std::move(config), std::move(*store),
                                                      std::move(verifiers), std::move(audit)));
}

AuthService::AuthService(AuthConfig config, db::AccountStore store,
                         std::vector<std::unique_ptr<db::AccountStore>> verifiers,
                         std::unique_ptr<AuditWriter> audit)
    : config_(std::move(config)),
      throttle_(config_.throttle),
      store_(std::move(store)),
      idle_verifiers_(std::move(verifiers)),
      audit_(std::move(audit)),
      token_cache_(config_.token_cache_ttl),
      displays_(config_.displays),
      display_code_throttle_(LoginThrottleConfig{
          config_.throttle.window, config_.throttle.max_failures_per_address,
          config_.throttle.max_failures_per_address, config_.throttle.max_tracked_keys}) {}

AuthService::~AuthService() = default;

Result<db::UserRecord> AuthService::verify(const std::string& username, const std::string& password,
                                           const std::string& remote_address, int& retry_after_s) {
  retry_after_s = throttle_.begin_attempt(username, remote_address);
  if (retry_after_s > 0) return throttled(retry_after_s);
  std::unique_ptr<db::AccountStore> verifier;
  {
    std::lock_guard lock(verifiers_mutex_);
    if (!idle_verifiers_.empty()) {
      verifier = std::move(idle_verifiers_.back());
      idle_verifiers_.pop_back();
    }
  }
  if (!verifier) {
    throttle_.finish_attempt(username, remote_address, false);
    retry_after_s = 1;
    return Error{engine::ErrorCode::too_many_requests,
                 "other logins are being checked; try again in 1 s", ""};
  }
  auto user = verifier->verify_password(username, password);
  {
    std::lock_guard lock(verifiers_mutex_);
    idle_verifiers_.push_back(std::move(verifier));
  }
  throttle_.finish_attempt(username, remote_address, !user);
  return user;
}

Result<LoginGrant> AuthService::login(const std::string& username, const std::string& password,
                                      const std::string& remote_address, int& retry_after_s) {
  const std::string resource = "user:" + username;
  auto user = verify(username, password, remote_address, retry_after_s);
  if (!user) {
    const int status = user.error().code == engine::ErrorCode::too_many_requests ? 429
                       : user.error().code == engine::ErrorCode::unauthorized    ? 401
                                                                                 : 500;
    audit(Principal{username, "", 0, ""}, "login_failed", resource, remote_address, status);
    return user.error();
  }
  Result<db::IssuedToken> issued = Error{engine::ErrorCode::internal_error, "", ""};
  {
    std::lock_guard lock(store_mutex_);
    issued = store_.issue_token(user->id, config_.tokens);
  }
  if (!issued) {
    audit(principal_of(*user), "login_failed", resource, remote_address, 500);
    return issued.error();
  }
  audit(principal_of(*user), "login", resource, remote_address, 200);
  LoginGrant grant{std::move(*issued), ""};
  grant.csrf_token = csrf_token_for(grant.issued.token);
  return grant;
}

Status AuthService::logout(const std::string& token, const Principal& who,
                           const std::string& remote_address) {
  Status revoked = engine::Ok{};
  {
    std::lock_guard lock(store_mutex_);
    revoked = store_.revoke_token(token);
  }
  token_cache_.forget_token(token);
  audit(who, "logout", "user:" + who.user, remote_address, revoked ? 200 : 500);
  if (revoked && on_revoked_) on_revoked_(who.user, token_id_for(token));
  return revoked;
}

Result<Principal> AuthService::authenticate(const std::string& token) {
  if (DisplayRegistry::is_display_token(token)) {
    if (auto display = displays_.authenticate(token)) return display_principal(*display);
    return Error{engine::ErrorCode::unauthorized,
                 "this patient screen's token is unknown, revoked or expired, or its session has "
                 "ended: ask the therapist for a new code",
                 ""};
  }
  const auto now = TokenCache::Clock::now();
  if (auto known = token_cache_.find(token, now)) return *known;
  const auto generation = token_cache_.generation();
  Result<std::optional<db::UserRecord>> user = std::optional<db::UserRecord>{};
  {
    std::lock_guard lock(store_mutex_);
    user = store_.authenticate_token(token, config_.tokens);
  }
  if (!user) return user.error();
  if (!*user)
    return Error{engine::ErrorCode::unauthorized,
                 "the token is unknown, expired or revoked: log in again", ""};
  Principal principal = principal_of(**user);
  token_cache_.put(token, principal, generation, now);
  return principal;
}

std::optional<Principal> AuthService::authenticate_from_memory(const std::string& token,
                                                               Authenticator::Recency recency) {
  if (DisplayRegistry::is_display_token(token)) {
    if (auto display = displays_.authenticate(token)) return display_principal(*display);
    return std::nullopt;  // authenticate() refuses it
  }
  const auto now = TokenCache::Clock::now();
  if (recency == Authenticator::Recency::current) return token_cache_.find(token, now);
  return token_cache_.find_recent(token, now, std::chrono::seconds(config_.tokens.idle_s));
}

Status AuthService::change_own_password(const Principal& who, const std::string& current_password,
                                        const std::string& new_password,
                                        const std::string& remote_address, int& retry_after_s) {
  const std::string resource = "user:" + who.user;
  auto user = verify(who.user, current_password, remote_address, retry_after_s);
  if (!user) {
    audit(who, "password_change_failed", resource, remote_address,
          user.error().code == engine::ErrorCode::too_many_requests ? 429 : 403);
    if (user.error().code == engine::ErrorCode::unauthorized)
      return Error{engine::ErrorCode::forbidden, "current_password is wrong", "current_password"};
    return user.error();
  }
  auto changed = set_password(who.user, new_password);
  audit(who, "password_change", resource, remote_address, changed ? 200 : 422);
  return changed;
}

Result<std::vector<db::UserRecord>> AuthService::list_users() {
  std::lock_guard lock(store_mutex_);
  return store_.list_users();
}

// Hashing a password takes 0.2 s: on a connection of its own, so token checks do not wait.
Result<db::UserRecord> AuthService::create_user(const std::string& username,
                                                const std::string& role,
                                                const std::string& password) {
  auto store = db::AccountStore::open(config_.db_path);
  if (!store) return store.error();
  return store->create_user(username, role, password);
}

Status AuthService::set_password(const std::string& username, const std::string& password) {
  auto store = db::AccountStore::open(config_.db_path);
  if (!store) return store.error();
  auto changed = store->set_password(username, password);
  token_cache_.forget_user(username);
  if (changed && on_revoked_) on_revoked_(username, "");
  return changed;
}

Status AuthService::disable_user(const std::string& username) {
  std::lock_guard lock(store_mutex_);
  auto users = store_.list_users();
  if (!users) return users.error();
  const auto target = std::find_if(users->begin(), users->end(),
                                   [&](const db::UserRecord& u) { return u.username == username; });
  if (target != users->end() && target->role == "admin" && !target->disabled) {
    const auto admins = std::count_if(users->begin(), users->end(), [](const db::UserRecord& u) {
      return u.role == "admin" && !u.disabled;
    });
    if (admins <= 1)
      return Error{engine::ErrorCode::conflict,
                   "'" + username + "' is the last enabled admin; add another first", "username"};
  }
  auto disabled = store_.disable_user(username);
  token_cache_.forget_user(username);
  if (disabled && on_revoked_) on_revoked_(username, "");
  return disabled;
}

Result<ExchangedDisplay> AuthService::exchange_display_code(
    const std::string& code, const std::string& remote_address,
    const std::function<bool(std::int64_t session_id)>& session_open, int& retry_after_s) {
  const std::string& key = remote_address;  // both of the throttle's keys: per address only
  retry_after_s = display_code_throttle_.begin_attempt(key, key);
  if (retry_after_s > 0) {
    audit(std::nullopt, "display_exchange_failed", "/api/displays/exchange", remote_address, 429);
    return Error{engine::ErrorCode::too_many_requests,
                 "too many wrong codes; try again in " + std::to_string(retry_after_s) + " s", ""};
  }
  auto exchanged = displays_.exchange(code);
  if (exchanged && session_open && !session_open(exchanged->session_id)) {
    displays_.end_session(exchanged->session_id);
    exchanged.reset();
  }
  display_code_throttle_.finish_attempt(key, key, !exchanged);
  if (!exchanged) {
    audit(std::nullopt, "display_exchange_failed", "/api/displays/exchange", remote_address, 404);
    return Error{engine::ErrorCode::not_found,
                 "no patient screen has this code (a code is good once, for " +
                     code_lifetime_text(config_.displays.code_ttl) +
                     "): ask the therapist for a new one",
                 "code"};
  }
  audit(display_principal(DisplayIdentity{exchanged->id, exchanged->session_id}),
        "display_exchange",
        "/api/sessions/" + std::to_string(exchanged->session_id) + "/displays/" + exchanged->id,
        remote_address, 200);
  return std::move(*exchanged);
}

void AuthService::audit(const std::optional<Principal>& who, const std::string& action,
                        const std::string& resource, const std::string& remote_address,
                        int status) {
  db::AuditEntry entry;
  if (who) {
    if (who->user_id > 0) entry.user_id = who->user_id;
    entry.username = who->user;
  }
  entry.action = action;
  entry.resource = resource;
  entry.remote_address = remote_address;
  entry.status = status;
  audit_->append(std::move(entry));
}

Result<std::vector<db::AuditEntry>> AuthService::list_audit(int limit,
                                                            std::optional<std::int64_t> before_id) {
  audit_->flush();
  std::lock_guard lock(store_mutex_);
  return store_.list_audit(limit, before_id);
}

}  // namespace bead::server
