#pragma once

#include "server/route_helpers.hpp"
#include "server/router.hpp"
#include "server/session_service.hpp"

namespace bead::server {

// Registers /healthz, the REST API under /api and the WebSocket /ws/sessions/{id}
// (docs/api.md) on the router.
void add_api_routes(Router& router, SessionService& service);

}  // namespace bead::server
