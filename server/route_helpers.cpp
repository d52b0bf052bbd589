#include "server/route_helpers.hpp"

#include <charconv>
#include <string>

#include "server/json_document.hpp"
#include "server/value_excerpt.hpp"

namespace bead::server {

using engine::Error;

http::status status_for(const Error& e) {
  if (e.code == "not_found") return http::status::not_found;
  if (e.code == "invalid_transition" || e.code == "conflict" || e.code == "patient_disabled")
    return http::status::conflict;
  if (e.code == "unauthorized") return http::status::unauthorized;
  if (e.code == "forbidden") return http::status::forbidden;
  if (e.code == "too_many_requests") return http::status::too_many_requests;
  if (e.code == "malformed_json") return http::status::bad_request;
  if (e.code == "shutting_down" || e.code == "pdf_unavailable" || e.code == "busy")
    return http::status::service_unavailable;
  if (e.code == "invalid_field" || e.code == "missing_field" || e.code == "unknown_field")
    return http::status::unprocessable_entity;
  return http::status::internal_server_error;
}

Response error_reply(const Error& e) {
  return error_response(status_for(e), e.code, e.message, e.field);
}

Response reply(const engine::Result<nlohmann::json>& result, http::status ok) {
  if (!result) return error_reply(result.error());
  return json_response(ok, *result);
}

engine::Result<std::int64_t> id_param(const RequestContext& c, std::string_view name) {
  const std::string_view text = c.params.path_param(name);
  std::int64_t id = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), id);
  if (ec != std::errc() || end != text.data() + text.size() || id <= 0)
    return Error{"not_found", "no resource with id '" + excerpt(text) + "'", ""};
  return id;
}

engine::Result<std::int64_t> index_param(const RequestContext& c, std::string_view name) {
  const std::string_view text = c.params.path_param(name);
  std::int64_t index = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), index);
  if (ec != std::errc() || end != text.data() + text.size() || index < 0)
    return Error{"not_found", "no " + std::string(name) + " '" + excerpt(text) + "'",
                 std::string(name)};
  return index;
}

engine::Result<nlohmann::json> body_json(const RequestContext& c) {
  auto body = parse_json_document(c.request.body(), "the request body");
  if (!body) return body.error();
  if (!body->is_object())
    return Error{"malformed_json", "the request body must be a JSON object", ""};
  return body;
}

}  // namespace bead::server
