#pragma once

#include "server/route_helpers.hpp"
#include "server/router.hpp"
#include "server/session_service.hpp"

namespace bead::server {

// Registers /healthz, the REST API under /api and the WebSocket /ws/sessions/{id}
// (docs/api.md) on the router.
struct ApiRoutesConfig {
  int io_threads = 4;  // of the HttpServer: PDF reports leave at least one of them free
};

void add_api_routes(Router& router, SessionService& service, const ApiRoutesConfig& config = {});

}  // namespace bead::server
