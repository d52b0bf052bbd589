#pragma once

#include <string>
#include <vector>

#include "server/auth_routes.hpp"
#include "server/auth_service.hpp"
#include "server/route_helpers.hpp"
#include "server/router.hpp"
#include "server/session_service.hpp"

namespace bead::server {

// Registers /healthz, the REST API under /api and the WebSocket /ws/sessions/{id}
// (docs/api.md) on the router, every /api route guarded by server/access_policy.
struct ApiRoutesConfig {
  int io_threads = 4;  // of the HttpServer: PDF reports leave at least one of them free
  // The accounts: the login, user and audit routes and the audit log. Null: none of them
  // (tests of the other routes, with an Authenticator of their own).
  AuthService* auth = nullptr;
  AuthRoutesConfig auth_routes;
  // WebSocket upgrades from a browser must come from the server's own origin (the scheme and
  // the Host the request was sent to) or one of these ("http://clinic.example:8080"); others
  // are refused with 403. Clients that send no Origin (not browsers) still need a token.
  std::vector<std::string> allowed_origins;
  int max_websockets_per_user = 16;  // more at once: 429
};

void add_api_routes(Router& router, SessionService& service, const ApiRoutesConfig& config = {});

}  // namespace bead::server
