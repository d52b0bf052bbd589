#include "server/http_types.hpp"

#include <utility>

namespace bead::server {

std::string dump_json(const nlohmann::json& value) {
  return value.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

Response json_response(http::status status, const nlohmann::json& body) {
  Response res{status, 11};
  res.set(http::field::content_type, "application/json");
  res.body() = dump_json(body);
  return res;
}

nlohmann::json error_object(std::string_view code, std::string_view message,
                            std::string_view field) {
  nlohmann::json error = {{"code", code}, {"message", message}};
  if (!field.empty()) error["field"] = field;
  return error;
}

Response error_response(http::status status, std::string_view code, std::string_view message,
                        std::string_view field) {
  return json_response(status, nlohmann::json{{"error", error_object(code, message, field)}});
}

Response text_response(http::status status, std::string body, std::string_view content_type) {
  Response res{status, 11};
  res.set(http::field::content_type, content_type);
  res.body() = std::move(body);
  return res;
}

}  // namespace bead::server
