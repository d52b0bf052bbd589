// Who may call which API route, decided from the route's pattern in one place, so that a route
// added later under /api/patients/{id}/... or /api/sessions/{id}/... is guarded without anyone
// remembering to (issue 8; the route matrix test checks every route of docs/api.md):
//
//   /api/auth/login                      public (Router::add_public)
//   /api/patients/{id}[/...]             the patient must be visible to the caller, else 404
//   /api/sessions/{id}[/...]             the session's patient must be, else 404
//   /api/users[/...], /api/audit         the admin role, else 403
//   anything else under /api             any logged-in user
//
// Every request on a patient or session route, and every admin route, is written to the audit
// log (action "VERB /pattern", resource = the request target, the status answered); logins and
// logouts are audited by AuthService.
#pragma once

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

}  // namespace bead::server
