// What the route handlers of the API share: errors as JSON replies, and the {id} parameter.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string_view>

#include "engine/core/result.hpp"
#include "server/http_types.hpp"
#include "server/router.hpp"

namespace bead::server {

// The HTTP status for an Error's code: not_found 404, invalid_transition / conflict /
// patient_disabled 409, malformed_json 400, unauthorized 401, forbidden 403, too_many_requests
// 429, field errors 422, shutting_down / busy / pdf_unavailable 503, anything else 500.
http::status status_for(const engine::Error& error);

// The error as a JSON reply with status_for's status.
Response error_reply(const engine::Error& error);

// A result as a JSON reply: the value with `ok`, or the error.
Response reply(const engine::Result<nlohmann::json>& result, http::status ok = http::status::ok);

// The request body as a JSON object (parse_json_document); "malformed_json" when it is not JSON,
// nests too deep, repeats a key, or is not an object.
engine::Result<nlohmann::json> body_json(const RequestContext& c);

// The path parameter `name` as a positive id; "not_found" otherwise.
engine::Result<std::int64_t> id_param(const RequestContext& c, std::string_view name = "id");

// The path parameter `name` as an index from 0; "not_found" (field `name`) otherwise.
engine::Result<std::int64_t> index_param(const RequestContext& c, std::string_view name);

// A handler that parses {id} first and answers 404 for one that cannot exist.
template <class F>
Handler with_id(F f) {
  return [f](const RequestContext& c) -> Reply {
    auto id = id_param(c);
    if (!id) return error_reply(id.error());
    return f(c, *id);
  };
}

}  // namespace bead::server
