#pragma once

#include "server/router.hpp"
#include "server/session_service.hpp"

namespace bead::server {

// Registers /healthz, the REST API under /api and the WebSocket /ws/sessions/{id}
// (docs/api.md) on the router.
void add_api_routes(Router& router, SessionService& service);

// The HTTP status for an Error's code: not_found 404, invalid_transition 409, malformed_json
// 400, field errors 422, anything else 500.
http::status status_for(const engine::Error& error);

}  // namespace bead::server
