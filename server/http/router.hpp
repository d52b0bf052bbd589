// Routes of the HTTP API and of the WebSocket endpoints.
//
// Patterns are absolute paths whose segments are literals or `{name}` parameters:
// "/api/patients/{id}/sessions". A parameter matches one non-empty segment; its value is
// percent-decoded. Matching is exact (no trailing-slash folding). When several patterns
// match a path, the one with a literal at the first segment where they differ wins
// ("/api/sessions/active" before "/api/sessions/{id}").
//
// Register every route before HttpServer::start(): the router is then read concurrently
// by the io threads without locking.
#pragma once

#include <chrono>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "server/http/authenticator.hpp"
#include "server/http/http_types.hpp"
#include "server/http/ws_connection.hpp"

namespace bead::server {

// What a handler gets for one request.
struct RequestContext {
  const Request& request;  // method, target, headers, body (string)
  RouteParams params;      // path and query parameters
  // Set (by the Authenticator) for /api routes and WebSocket upgrades; empty for public
  // routes (the login) and routes outside /api, such as /healthz, which are not
  // authenticated.
  std::optional<Principal> principal;
  std::string remote_address;  // the peer's IP address, e.g. "127.0.0.1"
  // When the server began handling the request (before authentication), e.g. for the e-stop
  // latency; the time of dispatch when the caller gave none.
  std::chrono::steady_clock::time_point received_at{};
};

// An HTTP handler. An exception becomes a logged 500 JSON error.
using Handler = std::function<Reply(const RequestContext&)>;

// Where a route's handler runs. `pool`: on the work pool (server/http/work_pool.hpp), where it may
// wait for the database, the disk or a renderer. `io`: on the io thread that read the request,
// before anything else that is queued: it must never wait (no database, no disk, no lock held
// by someone who does) and answers Reply::defer for whatever would; its request is
// authenticated from memory (Authenticator::authenticate_from_memory), on the urgent lane of
// the pool when that cannot decide. For the E-STOP's way to the robot.
enum class RouteThread { pool, io };

// Callbacks of a WebSocket endpoint; all run on the connection's io strand, one at a time
// per connection, and may be empty. Exceptions are logged (and refuse or close the
// connection in accept/on_open; on_message/on_close only log).
struct WsHandlers {
  // Before the upgrade is accepted, after authentication: return a response (404, 403, ...)
  // to refuse it, nullopt to accept.
  std::function<std::optional<Response>(const RequestContext&)> accept;
  // After the handshake; the place to subscribe the connection and send a hello frame.
  std::function<void(std::shared_ptr<WsConnection>, const RouteParams&)> on_open;
  // For every complete message received from the client (text or binary, as bytes).
  std::function<void(std::shared_ptr<WsConnection>, const std::string&)> on_message;
  // Once, when the connection has ended (closed by either side, failed or timed out).
  std::function<void(std::shared_ptr<WsConnection>)> on_close;
};

class Router {
 public:
  // Adds an HTTP route. Throws std::invalid_argument for a malformed pattern, a pattern
  // under /ws, or a route already registered for the same verb and path shape.
  void add(http::verb verb, std::string_view pattern, Handler handler,
           RouteThread thread = RouteThread::pool);
  // Adds a route under /api that needs no authentication (the login).
  void add_public(http::verb verb, std::string_view pattern, Handler handler);
  // Replaces the handler of every HTTP route added so far with wrap(pattern, verb, handler),
  // e.g. to guard and audit a family of routes in one place. Call before start().
  void wrap(const std::function<Handler(const std::string& pattern, http::verb verb,
                                        Handler handler)>& wrap);
  // Every HTTP route as "VERB /pattern", in the order added.
  std::vector<std::string> describe_routes() const;
  // Adds a WebSocket endpoint; the pattern must start with "/ws/". Throws like add().
  void add_websocket(std::string_view pattern, WsHandlers handlers);

  enum class MatchStatus { found, not_found, method_not_allowed };
  struct Match {
    MatchStatus status = MatchStatus::not_found;
    const Handler* handler = nullptr;  // set when found
    bool is_public = false;            // added with add_public
    RouteThread thread = RouteThread::pool;
    std::string pattern;  // the matched route's pattern when found
    RouteParams params;   // path and query parameters when found
    std::string allow;    // "GET, POST" when method_not_allowed
  };
  // Matches a request target ("/api/x?y=1"); the query part is parsed into params.query. HEAD
  // matches a GET route (the server sends the GET's header without its body).
  Match match(http::verb verb, std::string_view target) const;

  struct WsMatch {
    const WsHandlers* handlers = nullptr;  // null when no endpoint matches
    RouteParams params;
    std::string pattern;  // the matched endpoint's pattern
  };
  WsMatch match_websocket(std::string_view target) const;

  // Matches and runs the handler. Unknown path: 404 not_found; known path with another
  // verb: 405 method_not_allowed with an Allow header; handler exception: 500
  // internal_error (logged to stderr in one line). Never throws.
  Reply dispatch(const Request& request, std::optional<Principal> principal,
                 std::string remote_address) const;
  // The same for a match already made (of this request), received at `received_at`.
  Reply dispatch(const Request& request, Match found, std::optional<Principal> principal,
                 std::string remote_address,
                 std::chrono::steady_clock::time_point received_at) const;

 private:
  struct Segment {
    bool is_param = false;
    std::string text;  // literal text or parameter name
  };
  struct Route {
    std::string pattern;
    std::vector<Segment> segments;
    http::verb verb = http::verb::unknown;
    Handler handler;
    bool is_public = false;
    RouteThread thread = RouteThread::pool;
  };
  struct WsRoute {
    std::string pattern;
    std::vector<Segment> segments;
    WsHandlers handlers;
  };

  void add_route(http::verb verb, std::string_view pattern, Handler handler, bool is_public,
                 RouteThread thread);
  static std::vector<Segment> parse_pattern(std::string_view pattern);
  static bool same_shape(const std::vector<Segment>& a, const std::vector<Segment>& b);
  // Path params when `segments` matches the decoded path, nullopt otherwise.
  static std::optional<RouteParams> match_segments(const std::vector<Segment>& segments,
                                                   const std::vector<std::string>& path);
  // True when a is more specific than b (literal first where they differ).
  static bool more_specific(const std::vector<Segment>& a, const std::vector<Segment>& b);

  std::vector<Route> routes_;
  std::vector<WsRoute> ws_routes_;
};

// Runs a handler, turning an exception into a logged 500 JSON error. Never throws.
Reply run_handler(const Handler& handler, const RequestContext& context) noexcept;

// Logs `what` as an error event (server/http/log.hpp: level=error event=error msg="<what>").
void log_error(std::string_view what) noexcept;

// Splits a path into segments ("/a/b%2Fc" -> {"a", "b/c"}); nullopt on a malformed escape.
std::optional<std::vector<std::string>> split_path(std::string_view path);

}  // namespace bead::server
