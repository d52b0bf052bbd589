#include "server/api/route_helpers.hpp"

#include <charconv>
#include <string>

#include "server/json/json_document.hpp"
#include "server/json/value_excerpt.hpp"

namespace bead::server {

using engine::Error;

Response reply(const engine::Result<nlohmann::json>& result, http::status ok) {
  if (!result) return error_reply(result.error());
  return json_response(ok, *result);
}

engine::Result<std::int64_t> id_param(const RequestContext& c, std::string_view name) {
  const std::string_view text = c.params.path_param(name);
  std::int64_t id = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), id);
  if (ec != std::errc() || end != text.data() + text.size() || id <= 0)
    return Error{engine::ErrorCode::not_found, "no resource with id '" + excerpt(text) + "'", ""};
  return id;
}

engine::Result<std::int64_t> index_param(const RequestContext& c, std::string_view name) {
  const std::string_view text = c.params.path_param(name);
  std::int64_t index = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), index);
  if (ec != std::errc() || end != text.data() + text.size() || index < 0)
    return Error{engine::ErrorCode::not_found,
                 "no " + std::string(name) + " '" + excerpt(text) + "'", std::string(name)};
  return index;
}

engine::Result<nlohmann::json> body_json(const RequestContext& c) {
  auto body = parse_json_document(c.request.body(), "the request body");
  if (!body) return body.error();
  if (!body->is_object())
    return Error{engine::ErrorCode::malformed_json, "the request body must be a JSON object", ""};
  return body;
}

}  // namespace bead::server
