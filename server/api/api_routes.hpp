#pragma once

#include <string>
#include <vector>

#include "server/api/auth_routes.hpp"
#include "server/api/export_routes.hpp"
#include "server/api/route_helpers.hpp"
#include "server/api/services.hpp"
#include "server/auth/auth_service.hpp"
#include "server/http/router.hpp"
#include "server/http/work_pool.hpp"

namespace bead::server {

// Registers /healthz, the REST API under /api and the WebSocket /ws/sessions/{id}
// (docs/api.md) on the router, every /api route guarded by server/api/access_policy.
struct ApiRoutesConfig {
  // Reports and exports being made at once (each beyond is refused 503 busy with Retry-After
  // before any work): they hold a work pool thread for seconds, the PDFs a chromium each.
  ReportLimits report_limits;
  // Where a WebSocket message's work that may wait (the database) runs; null: on the
  // connection's strand (tests).
  WorkPool* pool = nullptr;
  // The accounts: the login, user and audit routes and the audit log. Null: none of them
  // (tests of the other routes, with an Authenticator of their own).
  AuthService* auth = nullptr;
  AuthRoutesConfig auth_routes;
  // WebSocket upgrades from a browser must come from the server's own origin (the scheme and
  // the Host the request was sent to) or one of these ("http://clinic.example:8080"); others
  // are refused with 403. Clients that send no Origin (not browsers) still need a token.
  std::vector<std::string> allowed_origins;
  // Names of this server beyond IP literals, "localhost" and the machine's name, for that
  // own-origin check (server/http/own_host.hpp): the names clients use to reach it.
  std::vector<std::string> public_hosts;
  int max_websockets_per_user = 16;  // more at once: 429
};

void add_api_routes(Router& router, Services& services, const ApiRoutesConfig& config = {});

}  // namespace bead::server
