#include "server/api/auth_routes.hpp"

#include <nlohmann/json.hpp>
#include <string>

#include "db/accounts.hpp"
#include "server/api/route_helpers.hpp"
#include "server/auth/token_authenticator.hpp"
#include "server/json/json_reader.hpp"
#include "server/json/record_json.hpp"

namespace bead::server {

namespace {

using engine::Error;
using engine::Result;
using nlohmann::json;

Response too_many(const Error& e, int retry_after_s) {
  Response res = error_reply(e);
  res.set(http::field::retry_after, std::to_string(retry_after_s));
  return res;
}

std::string cookie(const std::string& value, int max_age_s, bool secure) {
  return std::string(kTokenCookie) + "=" + value +
         "; Path=/; Max-Age=" + std::to_string(max_age_s) + "; HttpOnly; SameSite=Strict" +
         (secure ? "; Secure" : "");
}

std::string username_param(const RequestContext& c) {
  return std::string(c.params.path_param("username"));
}

Response ok() {
  return json_response(http::status::ok, {{"ok", true}});
}

Response status_reply(const engine::Status& status) {
  return status ? ok() : error_reply(status.error());
}

// A password field of a request: present, a string, at most the stored maximum (the minimum is
// AccountStore's to check, with its message).
std::string password_field(JsonReader& r, std::string_view name) {
  return r.string(name, std::nullopt, db::kMaxPasswordBytes);
}

}  // namespace

void add_auth_routes(Router& router, AuthService& auth, const AuthRoutesConfig& config) {
  router.add_public(http::verb::post, "/api/auth/login", [&auth, config](const RequestContext& c) {
    auto body = body_json(c);
    if (!body) return error_reply(body.error());
    JsonReader r(*body, "");
    r.only({"username", "password"});
    const std::string username = r.string("username", std::nullopt, db::kMaxUsernameBytes, true);
    const std::string password = password_field(r, "password");
    if (!r.ok()) return error_reply(*r.error());
    int retry_after_s = 0;
    auto grant = auth.login(username, password, c.remote_address, retry_after_s);
    if (!grant) {
      if (grant.error().code == engine::ErrorCode::too_many_requests)
        return too_many(grant.error(), retry_after_s);
      return error_reply(grant.error());
    }
    Response res = json_response(http::status::ok, {{"token", grant->issued.token},
                                                    {"expires_at", grant->issued.expires_at},
                                                    {"csrf_token", grant->csrf_token},
                                                    {"user", user_json(grant->issued.user)}});
    res.set(http::field::set_cookie,
            cookie(grant->issued.token, auth.token_policy().absolute_s, config.secure_cookie));
    res.set(http::field::cache_control, "no-store");
    return res;
  });

  router.add(http::verb::post, "/api/auth/logout", [&auth, config](const RequestContext& c) {
    auto presented = presented_token(c.request);
    if (presented && *presented)
      (void)auth.logout((*presented)->token, *c.principal, c.remote_address);
    Response res = ok();
    res.set(http::field::set_cookie, cookie("", 0, config.secure_cookie));
    return res;
  });

  router.add(http::verb::get, "/api/auth/me", [](const RequestContext& c) {
    auto presented = presented_token(c.request);
    json me = {{"user",
                {{"id", c.principal->user_id},
                 {"username", c.principal->user},
                 {"role", c.principal->role}}}};
    if (presented && *presented) me["csrf_token"] = csrf_token_for((*presented)->token);
    Response res = json_response(http::status::ok, me);
    res.set(http::field::cache_control, "no-store");
    return res;
  });

  router.add(http::verb::post, "/api/auth/password", [&auth](const RequestContext& c) {
    auto body = body_json(c);
    if (!body) return error_reply(body.error());
    JsonReader r(*body, "");
    r.only({"current_password", "new_password"});
    const std::string current = password_field(r, "current_password");
    const std::string fresh = password_field(r, "new_password");
    if (!r.ok()) return error_reply(*r.error());
    int retry_after_s = 0;
    auto changed =
        auth.change_own_password(*c.principal, current, fresh, c.remote_address, retry_after_s);
    if (!changed && changed.error().code == engine::ErrorCode::too_many_requests)
      return too_many(changed.error(), retry_after_s);
    if (!changed && changed.error().field == "password")
      return error_reply(
          Error{changed.error().code, "new_password: " + changed.error().message, "new_password"});
    return status_reply(changed);
  });

  router.add(http::verb::get, "/api/users", [&auth](const RequestContext&) {
    auto users = auth.list_users();
    if (!users) return error_reply(users.error());
    json list = json::array();
    for (const auto& u : *users) list.push_back(user_json(u));
    return json_response(http::status::ok, {{"users", list}});
  });

  router.add(http::verb::post, "/api/users", [&auth](const RequestContext& c) {
    auto body = body_json(c);
    if (!body) return error_reply(body.error());
    JsonReader r(*body, "");
    r.only({"username", "role", "password"});
    const std::string username = r.string("username", std::nullopt, db::kMaxUsernameBytes);
    const std::string role = r.one_of("role", std::nullopt, {"admin", "therapist"});
    const std::string password = password_field(r, "password");
    if (!r.ok()) return error_reply(*r.error());
    auto user = auth.create_user(username, role, password);
    if (!user) return error_reply(user.error());
    return json_response(http::status::created, user_json(*user));
  });

  router.add(http::verb::post, "/api/users/{username}/password", [&auth](const RequestContext& c) {
    auto body = body_json(c);
    if (!body) return error_reply(body.error());
    JsonReader r(*body, "");
    r.only({"password"});
    const std::string password = password_field(r, "password");
    if (!r.ok()) return error_reply(*r.error());
    return status_reply(auth.set_password(username_param(c), password));
  });

  router.add(http::verb::post, "/api/users/{username}/disable", [&auth](const RequestContext& c) {
    return status_reply(auth.disable_user(username_param(c)));
  });

  router.add(http::verb::get, "/api/audit", [&auth](const RequestContext& c) {
    long long limit = 100;
    std::optional<std::int64_t> before;
    const auto parse = [](std::string_view text, long long& out) {
      try {
        std::size_t used = 0;
        out = std::stoll(std::string(text), &used);
        return used == text.size();
      } catch (...) {
        return false;
      }
    };
    if (auto text = c.params.query_param("limit");
        text && (!parse(*text, limit) || limit < 1 || limit > 1000))
      return error_reply(Error{engine::ErrorCode::invalid_field,
                               "limit must be an integer from 1 to 1000", "limit"});
    if (auto text = c.params.query_param("before")) {
      long long value = 0;
      if (!parse(*text, value) || value < 1)
        return error_reply(Error{engine::ErrorCode::invalid_field,
                                 "before must be a positive audit entry id", "before"});
      before = value;
    }
    auto entries = auth.list_audit(static_cast<int>(limit), before);
    if (!entries) return error_reply(entries.error());
    json list = json::array();
    for (const auto& e : *entries) list.push_back(audit_entry_json(e));
    return json_response(http::status::ok, {{"entries", list}});
  });
}

}  // namespace bead::server
