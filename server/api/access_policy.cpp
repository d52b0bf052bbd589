#include "server/api/access_policy.hpp"

#include <memory>
#include <optional>
#include <string>

#include "server/api/route_helpers.hpp"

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
  return error_response(http::status::forbidden, engine::ErrorCode::forbidden,
                        "this needs the admin role");
}

// The rule decided from memory when it can be (a live session's owner, a role), nullopt when
// only the database can tell.
std::optional<engine::Status> check_from_memory(RouteAccess access, Services& services,
                                                const RequestContext& c) {
  const Principal& who = *c.principal;
  switch (access) {
    case RouteAccess::open:
    case RouteAccess::any_user:
      return engine::Status{engine::Ok{}};
    case RouteAccess::admin:
      if (who.role != "admin")
        return engine::Status{
            engine::Error{engine::ErrorCode::forbidden, "this needs the admin role", ""}};
      return engine::Status{engine::Ok{}};
    case RouteAccess::patient:
      return std::nullopt;
    case RouteAccess::session: {
      auto id = id_param(c);
      if (!id) return engine::Status{id.error()};
      return services.sessions->check_live_session_access(*id, who);
    }
  }
  return engine::Status{engine::Ok{}};
}

engine::Status check(RouteAccess access, Services& services, const RequestContext& c) {
  if (auto known = check_from_memory(access, services, c)) return *known;
  auto id = id_param(c);
  if (!id) return id.error();
  return access == RouteAccess::patient
             ? services.patients.check_patient_access(*id, *c.principal)
             : services.sessions->check_session_access(*id, *c.principal);
}

// Runs what is left of a reply on this (pool) thread.
Reply completed(Reply reply, const RequestContext& c) {
  while (reply.later) {
    auto later = std::move(reply.later);
    reply = run_handler([&later](const RequestContext& r) { return later(r); }, c);
  }
  return reply;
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

void guard_api_routes(Router& router, Services& services, AuthService* auth) {
  router.wrap(
      [&services, auth](const std::string& pattern, http::verb verb, Handler inner) -> Handler {
        const RouteAccess access = access_for(pattern);
        if (access == RouteAccess::open) return inner;
        const bool audited = access != RouteAccess::any_user || under(pattern, "/api/patients") ||
                             under(pattern, "/api/sessions");
        const std::string action = std::string(http::to_string(verb)) + " " + pattern;
        // The rule, the handler and the audit entry with the status answered; what needs the
        // database is deferred to the work pool (a handler on an io thread must not wait).
        auto guarded = std::make_shared<Handler>(std::move(inner));
        const auto note = [auth, audited, action](const Reply& answer, const RequestContext& c) {
          if (audited && auth != nullptr)
            auth->audit(c.principal, action, std::string(c.request.target()), c.remote_address,
                        static_cast<int>(answer.result_int()));
        };
        const auto decided = [note, guarded](const engine::Status& allowed,
                                             const RequestContext& c) -> Reply {
          if (!allowed) {
            Reply refused = allowed.error().code == engine::ErrorCode::forbidden
                                ? Reply(forbidden())
                                : Reply(error_reply(allowed.error()));
            note(refused, c);
            return refused;
          }
          Reply answer = run_handler(*guarded, c);
          if (!answer.later) {
            note(answer, c);
            return answer;
          }
          return Reply::defer([answer = std::move(answer), note](const RequestContext& r) {
            Reply done = completed(answer, r);
            note(done, r);
            return done;
          });
        };
        return [&services, access, decided](const RequestContext& c) -> Reply {
          if (!c.principal)
            return error_response(http::status::unauthorized, engine::ErrorCode::unauthorized,
                                  "authentication required");
          if (auto known = check_from_memory(access, services, c)) return decided(*known, c);
          return Reply::defer([&services, access, decided](const RequestContext& r) {
            return completed(decided(check(access, services, r), r), r);
          });
        };
      });
}

}  // namespace bead::server
