#include "server/api/access_policy.hpp"

#include <memory>
#include <optional>
#include <string>

#include "engine/therapy/session_state.hpp"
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

// The rule decided from memory when it can be (a live session's owner, a role, a patient
// screen), nullopt when only the database can tell. `display_view`: the route is GET
// kDisplayViewPattern.
std::optional<engine::Status> check_from_memory(RouteAccess access, bool display_view,
                                                Services& services, const RequestContext& c) {
  const Principal& who = *c.principal;
  if (!who.display_id.empty()) {
    if (!display_view) return engine::Status{not_for_display()};
    auto id = id_param(c);
    if (!id || *id != who.display_session_id) return engine::Status{not_for_display()};
    return engine::Status{engine::Ok{}};
  }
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

engine::Status check(RouteAccess access, bool display_view, Services& services,
                     const RequestContext& c) {
  if (auto known = check_from_memory(access, display_view, services, c)) return *known;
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

engine::Error not_for_display() {
  return engine::Error{engine::ErrorCode::not_found,
                       "not found: a patient screen's token reaches only GET "
                       "/api/sessions/{id}/display and the WebSocket /ws/sessions/{id}/patient "
                       "of its own session",
                       ""};
}

bool session_has_ended(const nlohmann::json& session) {
  const auto state = session.find("state");
  if (state == session.end() || !state->is_string()) return false;
  const auto parsed = engine::session_state_from_string(state->get<std::string>());
  return parsed && engine::is_terminal(*parsed);
}

engine::Status check_live_socket(LiveSocket socket, SessionService& sessions,
                                 DisplayRegistry* displays, const Principal& who,
                                 std::int64_t session_id) {
  if (who.display_id.empty()) return sessions.check_session_access(session_id, who);
  if (socket != LiveSocket::patient || who.display_session_id != session_id)
    return not_for_display();
  auto session = sessions.get_session(session_id);
  if (!session) return session.error();
  if (session_has_ended(*session)) {
    if (displays != nullptr) displays->end_session(session_id);
    return engine::Error{engine::ErrorCode::unauthorized,
                         "session " + std::to_string(session_id) +
                             " has ended: this patient screen's token no longer works",
                         ""};
  }
  return engine::Ok{};
}

RouteAccess access_for(std::string_view pattern) {
  if (!under(pattern, "/api")) return RouteAccess::open;
  if (pattern == "/api/auth/login" || pattern == kDisplayExchangePattern) return RouteAccess::open;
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
        const bool display_view = verb == http::verb::get && pattern == kDisplayViewPattern;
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
        return [&services, access, display_view, decided](const RequestContext& c) -> Reply {
          if (!c.principal)
            return error_response(http::status::unauthorized, engine::ErrorCode::unauthorized,
                                  "authentication required");
          if (auto known = check_from_memory(access, display_view, services, c))
            return decided(*known, c);
          return Reply::defer([&services, access, display_view, decided](const RequestContext& r) {
            return completed(decided(check(access, display_view, services, r), r), r);
          });
        };
      });
}

}  // namespace bead::server
