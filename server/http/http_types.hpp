// Request/response types of the HTTP layer and helpers that build JSON, error and text
// responses. Handlers build a response with these helpers; the session fills in the HTTP
// version, keep-alive, Content-Length and the Server header before it is written.
#pragma once

#include <boost/beast/http.hpp>
#include <functional>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>

#include "engine/core/error_code.hpp"
#include "server/http/body_stream.hpp"

namespace bead::server {

namespace http = boost::beast::http;

using Request = http::request<http::string_body>;
using Response = http::response<http::string_body>;

struct RequestContext;
struct Reply;

// The rest of a handler's work, to run on the work pool (server/http/work_pool.hpp) with the same
// request: what a handler that runs on an io thread answers when it would have to wait.
using LaterHandler = std::function<Reply(const RequestContext&)>;

// What a handler answers: a Response, or with `stream` set, the status and headers of a
// response whose body is sent from the stream with chunked transfer encoding, or with `later`
// set, no answer yet: the server runs `later` on its work pool and answers what it returns.
struct Reply : Response {
  std::shared_ptr<BodyStream> stream;
  LaterHandler later;

  static Reply defer(LaterHandler then) {
    Reply r;
    r.later = std::move(then);
    return r;
  }

  Reply() = default;
  Reply(Response response) : Response(std::move(response)) {}  // NOLINT: implicit on purpose
  Reply(Response head, std::shared_ptr<BodyStream> body)
      : Response(std::move(head)), stream(std::move(body)) {}
};

// Parameters of a matched route.
struct RouteParams {
  // The `{name}` segments of the route pattern, percent-decoded ("/api/patients/{id}" on
  // "/api/patients/12" gives path["id"] == "12").
  std::map<std::string, std::string, std::less<>> path;
  // The query string, percent-decoded with '+' as space. A key given twice keeps its last
  // value; a key without '=' maps to "".
  std::map<std::string, std::string, std::less<>> query;

  // The path parameter, "" when the pattern has no such name.
  std::string_view path_param(std::string_view name) const;
  // The query parameter, nullopt when absent.
  std::optional<std::string_view> query_param(std::string_view name) const;
};

// "%41+b" -> "A+b" ("A b" with plus_is_space); nullopt on a malformed escape ("%4", "%zz").
std::optional<std::string> percent_decode(std::string_view text, bool plus_is_space = false);

// Splits a request target at the first '?': {"/a/b", "x=1"}; the query is "" when absent.
std::pair<std::string_view, std::string_view> split_target(std::string_view target);

// Parses "a=1&b=x%20y&c" (see RouteParams::query). Malformed escapes are kept verbatim.
std::map<std::string, std::string, std::less<>> parse_query(std::string_view query);

// JSON serialisation used for every response: compact, invalid UTF-8 replaced (never throws).
std::string dump_json(const nlohmann::json& value);

// A response with `body` serialised as JSON and Content-Type application/json.
Response json_response(http::status status, const nlohmann::json& body);

// The error object {"code", "message"[, "field"]}; "field" only when `field` is not empty.
// Also the "error" member of WebSocket command results.
nlohmann::json error_object(engine::ErrorCode code, std::string_view message,
                            std::string_view field = {});

// {"error": error_object(code, message, field)} with the given status.
Response error_response(http::status status, engine::ErrorCode code, std::string_view message,
                        std::string_view field = {});

// A response with a raw body and the given Content-Type (e.g. "text/csv; charset=utf-8").
Response text_response(http::status status, std::string body,
                       std::string_view content_type = "text/plain; charset=utf-8");

}  // namespace bead::server
