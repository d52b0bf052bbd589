// Who may call which API route, decided from the route's pattern in one place, so that a route
// added later under /api/patients/{id}/... or /api/sessions/{id}/... is guarded without anyone
// remembering to (issue 8; the route matrix test checks every route of docs/api.md):
//
//   /api/auth/login,
//   /api/displays/exchange               public (Router::add_public); the exchange is audited by
//                                        AuthService
//   /api/patients/{id}[/...]             the patient must be visible to the caller, else 404
//   /api/sessions/{id}[/...]             the session's patient must be, else 404
//   /api/users[/...], /api/audit         the admin role, else 403
//   anything else under /api             any logged-in user
//
// A patient screen (a Principal with display_id, server/auth/display_registry.hpp) is refused
// with 404 not_found on every route, whatever the rule above (as if the route did not exist for
// it: it learns nothing of any id), but GET /api/sessions/{id}/display of its own session. Of
// the WebSockets it may open only /ws/sessions/{id}/patient of its own session
// (check_live_socket).
//
// Every request on a patient or session route, and every admin route, is written to the audit
// log (action "VERB /pattern", resource = the request target, the status answered); logins and
// logouts are audited by AuthService.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string_view>

#include "server/api/services.hpp"
#include "server/auth/auth_service.hpp"
#include "server/http/router.hpp"

namespace bead::server {

enum class RouteAccess { open, any_user, admin, patient, session };

RouteAccess access_for(std::string_view pattern);

// Wraps every /api route of `router` with its access rule and the audit log. `auth` null: no
// audit (tests of the routes alone).
void guard_api_routes(Router& router, Services& services, AuthService* auth);

// The one route a patient screen may call (GET, its own session's).
inline constexpr std::string_view kDisplayViewPattern = "/api/sessions/{id}/display";
// Where the patient page exchanges its code (public, like the login).
inline constexpr std::string_view kDisplayExchangePattern = "/api/displays/exchange";

// A session's WebSockets: /ws/sessions/{id} (the therapist's live view) and
// /ws/sessions/{id}/patient (the patient screen's).
enum class LiveSocket { session, patient };

// Who may open a session's WebSocket. Therapists and admins: both, on a session they may see
// (SessionService::check_session_access, "not_found" otherwise). A patient screen: only
// LiveSocket::patient of its own session ("not_found" otherwise), while the session has not
// ended: once it has, "unauthorized" and the session's displays end (`displays`, may be null).
// May read the database: for an upgrade's accept, which runs on the work pool.
engine::Status check_live_socket(LiveSocket socket, SessionService& sessions,
                                 DisplayRegistry* displays, const Principal& who,
                                 std::int64_t session_id);

// Whether a session as SessionService::get_session shows it has ended (a terminal state).
bool session_has_ended(const nlohmann::json& session);

// What a patient screen is told on a route it may not call (404 not_found).
engine::Error not_for_display();

}  // namespace bead::server
