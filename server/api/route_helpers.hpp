// What the route handlers of the API share: results as JSON replies, the body, the {id} parameter.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string_view>

#include "engine/core/result.hpp"
#include "server/http/error_reply.hpp"
#include "server/http/http_types.hpp"
#include "server/http/router.hpp"

namespace bead::server {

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
