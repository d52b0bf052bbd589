// Request/response types of the HTTP layer and helpers that build JSON, error and text
// responses. Handlers build a response with these helpers; the session fills in the HTTP
// version, keep-alive, Content-Length and the Server header before it is written.
#pragma once

#include <boost/beast/http.hpp>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

namespace bead::server {

namespace http = boost::beast::http;

using Request = http::request<http::string_body>;
using Response = http::response<http::string_body>;

// JSON serialisation used for every response: compact, invalid UTF-8 replaced (never throws).
std::string dump_json(const nlohmann::json& value);

// A response with `body` serialised as JSON and Content-Type application/json.
Response json_response(http::status status, const nlohmann::json& body);

// The error object {"code", "message"[, "field"]}; "field" only when `field` is not empty.
// Also the "error" member of WebSocket command results.
nlohmann::json error_object(std::string_view code, std::string_view message,
                            std::string_view field = {});

// {"error": error_object(code, message, field)} with the given status.
Response error_response(http::status status, std::string_view code, std::string_view message,
                        std::string_view field = {});

// A response with a raw body and the given Content-Type (e.g. "text/csv; charset=utf-8").
Response text_response(http::status status, std::string body,
                       std::string_view content_type = "text/plain; charset=utf-8");

}  // namespace bead::server
