// Errors as HTTP replies: the status for an Error's code and the JSON error body.
#pragma once

#include "engine/core/result.hpp"
#include "server/http/http_types.hpp"

namespace bead::server {

// The HTTP status for an Error's code: not_found 404, invalid_transition / conflict /
// patient_disabled 409, malformed_json 400, unauthorized 401, forbidden 403, too_many_requests
// 429, field errors 422, shutting_down / busy / pdf_unavailable 503, anything else 500.
http::status status_for(const engine::Error& error);

// The error as a JSON reply with status_for's status.
Response error_reply(const engine::Error& error);

}  // namespace bead::server
