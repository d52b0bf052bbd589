#include "server/access_policy.hpp"

#include <string>

#include "server/route_helpers.hpp"

namespace bead::server {

namespace {

bool starts_with(std::string_view text, std::string_view prefix) {
  return text.substr(0, prefix.size()) == prefix;
}

bool under(std::string_view pattern, std::string_view root) {
  return pattern == root || (starts_with(pattern, root) && pattern.size() > root.size() &&
                             pattern[root.size()] == '/');
}

Reply forbidden() {
  return error_response(http::status::forbidden, "forbidden", "this needs the admin role");
}

engine::Status check(RouteAccess access, SessionService& service, const RequestContext& c) {
  const Principal& who = *c.principal;
  switch (access) {
    case RouteAccess::open:
    case RouteAccess::any_user:
      return engine::Ok{};
    case RouteAccess::admin:
      if (who.role != "admin") return engine::Error{"forbidden", "this needs the admin role", ""};
      return engine::Ok{};
    case RouteAccess::patient:
    case RouteAccess::session: {
      auto id = id_param(c);
      if (!id) return id.error();
      return access == RouteAccess::patient ? service.check_patient_access(*id, who)
                                            : service.check_session_access(*id, who);
    }
  }
  return engine::Ok{};
}

}  // namespace

RouteAccess access_for(std::string_view pattern) {
  if (!under(pattern, "/api")) return RouteAccess::open;
  if (pattern == "/api/auth/login") return RouteAccess::open;
  if (starts_with(pattern, "/api/patients/{id}")) return RouteAccess::patient;
  if (starts_with(pattern, "/api/sessions/{id}")) return RouteAccess::session;
  if (under(pattern, "/api/users") || under(pattern, "/api/audit")) return RouteAccess::admin;
  return RouteAccess::any_user;
}

void guard_api_routes(Router& router, SessionService& service, AuthService* auth) {
  router.wrap([&service, auth](const std::string& pattern, http::verb verb,
                               Handler inner) -> Handler {
    const RouteAccess access = access_for(pattern);
    if (access == RouteAccess::open) return inner;
    const bool audited = access != RouteAccess::any_user || under(pattern, "/api/patients") ||
                         under(pattern, "/api/sessions");
    const std::string action = std::string(http::to_string(verb)) + " " + pattern;
    return [&service, auth, access, audited, action,
            inner = std::move(inner)](const RequestContext& c) -> Reply {
      if (!c.principal)
        return error_response(http::status::unauthorized, "unauthorized",
                              "authentication required");
      const engine::Status allowed = check(access, service, c);
      Reply answer = allowed                               ? run_handler(inner, c)
                     : allowed.error().code == "forbidden" ? Reply(forbidden())
                                                           : Reply(error_reply(allowed.error()));
      if (audited && auth != nullptr) {
        auth->audit(c.principal, action, std::string(c.request.target()), c.remote_address,
                    static_cast<int>(answer.result_int()));
      }
      return answer;
    };
  });
}

}  // namespace bead::server
