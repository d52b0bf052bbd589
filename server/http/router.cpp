#include "server/http/router.hpp"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <exception>
#include <set>
#include <stdexcept>
#include <utility>

#include "server/http/log.hpp"

namespace bead::server {

namespace {

bool valid_param_name(std::string_view name) {
  if (name.empty()) return false;
  return std::all_of(name.begin(), name.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_';
  });
}

std::string describe(const Request& request) {
  std::string text{request.method_string()};
  text += ' ';
  text += request.target();
  return text;
}

}  // namespace

void log_error(std::string_view what) noexcept {
  try {
    log_event(LogLevel::error, "error", {{"msg", std::string(what)}});
  } catch (...) {
    // Nothing sensible left to do.
  }
}

std::optional<std::vector<std::string>> split_path(std::string_view path) {
  std::vector<std::string> segments;
  if (path.empty() || path.front() != '/') return std::nullopt;
  if (path == "/") return segments;
  std::string_view rest = path.substr(1);
  while (true) {
    const auto slash = rest.find('/');
    auto decoded = percent_decode(rest.substr(0, slash));
    if (!decoded) return std::nullopt;
    segments.push_back(*std::move(decoded));
    if (slash == std::string_view::npos) break;
    rest = rest.substr(slash + 1);
  }
  return segments;
}

std::vector<Router::Segment> Router::parse_pattern(std::string_view pattern) {
  if (pattern.empty() || pattern.front() != '/') {
    throw std::invalid_argument("route pattern must start with '/': " + std::string{pattern});
  }
  std::vector<Segment> segments;
  std::set<std::string, std::less<>> names;
  if (pattern == "/") return segments;
  std::string_view rest = pattern.substr(1);
  while (true) {
    const auto slash = rest.find('/');
    const std::string_view text = rest.substr(0, slash);
    Segment segment;
    if (!text.empty() && text.front() == '{') {
      if (text.size() < 3 || text.back() != '}' ||
          !valid_param_name(text.substr(1, text.size() - 2))) {
        throw std::invalid_argument("malformed parameter '" + std::string{text} +
                                    "' in route pattern " + std::string{pattern});
      }
      segment.is_param = true;
      segment.text = std::string{text.substr(1, text.size() - 2)};
      if (!names.insert(segment.text).second) {
        throw std::invalid_argument("duplicate parameter '" + segment.text + "' in route pattern " +
                                    std::string{pattern});
      }
    } else {
      if (text.find_first_of("{}") != std::string_view::npos) {
        throw std::invalid_argument("a parameter must be a whole segment in route pattern " +
                                    std::string{pattern});
      }
      segment.text = std::string{text};
    }
    segments.push_back(std::move(segment));
    if (slash == std::string_view::npos) break;
    rest = rest.substr(slash + 1);
  }
  return segments;
}

bool Router::same_shape(const std::vector<Segment>& a, const std::vector<Segment>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i].is_param != b[i].is_param) return false;
    if (!a[i].is_param && a[i].text != b[i].text) return false;
  }
  return true;
}

std::optional<RouteParams> Router::match_segments(const std::vector<Segment>& segments,
                                                  const std::vector<std::string>& path) {
  if (segments.size() != path.size()) return std::nullopt;
  RouteParams params;
  for (std::size_t i = 0; i < segments.size(); ++i) {
    if (segments[i].is_param) {
      if (path[i].empty()) return std::nullopt;
      params.path.emplace(segments[i].text, path[i]);
    } else if (segments[i].text != path[i]) {
      return std::nullopt;
    }
  }
  return params;
}

bool Router::more_specific(const std::vector<Segment>& a, const std::vector<Segment>& b) {
  for (std::size_t i = 0; i < a.size() && i < b.size(); ++i) {
    if (a[i].is_param != b[i].is_param) return !a[i].is_param;
  }
  return false;
}

void Router::add(http::verb verb, std::string_view pattern, Handler handler, RouteThread thread) {
  add_route(verb, pattern, std::move(handler), false, thread);
}

void Router::add_public(http::verb verb, std::string_view pattern, Handler handler) {
  add_route(verb, pattern, std::move(handler), true, RouteThread::pool);
}

void Router::add_route(http::verb verb, std::string_view pattern, Handler handler, bool is_public,
                       RouteThread thread) {
  if (pattern == "/ws" || pattern.substr(0, 4) == "/ws/") {
    throw std::invalid_argument("HTTP routes may not live under /ws: " + std::string{pattern});
  }
  if (!handler) throw std::invalid_argument("empty handler for " + std::string{pattern});
  auto segments = parse_pattern(pattern);
  for (const auto& route : routes_) {
    if (route.verb == verb && same_shape(route.segments, segments)) {
      throw std::invalid_argument("route " + std::string{http::to_string(verb)} + " " +
                                  std::string{pattern} + " clashes with " + route.pattern);
    }
  }
  routes_.push_back(Route{std::string{pattern}, std::move(segments), verb, std::move(handler),
                          is_public, thread});
}

void Router::wrap(
    const std::function<Handler(const std::string&, http::verb, Handler)>& wrap_route) {
  for (auto& route : routes_) {
    route.handler = wrap_route(route.pattern, route.verb, std::move(route.handler));
    if (!route.handler)
      throw std::invalid_argument("wrap gave an empty handler for " + route.pattern);
  }
}

std::vector<std::string> Router::describe_routes() const {
  std::vector<std::string> out;
  for (const auto& route : routes_)
    out.push_back(std::string{http::to_string(route.verb)} + " " + route.pattern);
  for (const auto& route : ws_routes_) out.push_back("WS " + route.pattern);
  return out;
}

void Router::add_websocket(std::string_view pattern, WsHandlers handlers) {
  if (pattern.substr(0, 4) != "/ws/") {
    throw std::invalid_argument("WebSocket routes must start with /ws/: " + std::string{pattern});
  }
  auto segments = parse_pattern(pattern);
  for (const auto& route : ws_routes_) {
    if (same_shape(route.segments, segments)) {
      throw std::invalid_argument("WebSocket route " + std::string{pattern} + " clashes with " +
                                  route.pattern);
    }
  }
  ws_routes_.push_back(WsRoute{std::string{pattern}, std::move(segments), std::move(handlers)});
}

Router::Match Router::match(http::verb verb, std::string_view target) const {
  Match result;
  const auto [raw_path, raw_query] = split_target(target);
  const auto path = split_path(raw_path);
  if (!path) return result;

  const Route* best = nullptr;
  std::vector<http::verb> allowed;
  const auto answers = [verb](http::verb route_verb) {
    return route_verb == verb || (verb == http::verb::head && route_verb == http::verb::get);
  };
  for (const auto& route : routes_) {
    auto params = match_segments(route.segments, *path);
    if (!params) continue;
    for (const auto v : {route.verb, http::verb::head}) {
      if (v == http::verb::head && route.verb != http::verb::get) continue;
      if (std::find(allowed.begin(), allowed.end(), v) == allowed.end()) allowed.push_back(v);
    }
    if (!answers(route.verb)) continue;
    if (best == nullptr || more_specific(route.segments, best->segments)) {
      best = &route;
      result.params = *std::move(params);
    }
  }
  if (best != nullptr) {
    result.status = MatchStatus::found;
    result.handler = &best->handler;
    result.is_public = best->is_public;
    result.thread = best->thread;
    result.pattern = best->pattern;
    result.params.query = parse_query(raw_query);
    return result;
  }
  if (!allowed.empty()) {
    result.status = MatchStatus::method_not_allowed;
    std::sort(allowed.begin(), allowed.end());
    for (const auto v : allowed) {
      if (!result.allow.empty()) result.allow += ", ";
      result.allow += http::to_string(v);
    }
  }
  return result;
}

Router::WsMatch Router::match_websocket(std::string_view target) const {
  WsMatch result;
  const auto [raw_path, raw_query] = split_target(target);
  const auto path = split_path(raw_path);
  if (!path) return result;
  const WsRoute* best = nullptr;
  for (const auto& route : ws_routes_) {
    auto params = match_segments(route.segments, *path);
    if (!params) continue;
    if (best == nullptr || more_specific(route.segments, best->segments)) {
      best = &route;
      result.params = *std::move(params);
    }
  }
  if (best != nullptr) {
    result.handlers = &best->handlers;
    result.params.query = parse_query(raw_query);
    result.pattern = best->pattern;
  }
  return result;
}

Reply Router::dispatch(const Request& request, std::optional<Principal> principal,
                       std::string remote_address) const {
  const auto received_at = std::chrono::steady_clock::now();
  try {
    return dispatch(request, match(request.method(), request.target()), std::move(principal),
                    std::move(remote_address), received_at);
  } catch (const std::exception& e) {
    log_error("routing " + describe(request) + " failed: " + e.what());
  } catch (...) {
    log_error("routing " + describe(request) + " failed");
  }
  return error_response(http::status::internal_server_error, engine::ErrorCode::internal_error,
                        "internal server error");
}

Reply Router::dispatch(const Request& request, Match found, std::optional<Principal> principal,
                       std::string remote_address,
                       std::chrono::steady_clock::time_point received_at) const {
  try {
    switch (found.status) {
      case MatchStatus::not_found:
        return error_response(http::status::not_found, engine::ErrorCode::not_found,
                              "no route for " + std::string{split_target(request.target()).first});
      case MatchStatus::method_not_allowed: {
        auto res = error_response(
            http::status::method_not_allowed, engine::ErrorCode::method_not_allowed,
            std::string{request.method_string()} + " is not allowed here; allowed: " + found.allow);
        res.set(http::field::allow, found.allow);
        return res;
      }
      case MatchStatus::found:
        break;
    }
    const RequestContext context{request, std::move(found.params), std::move(principal),
                                 std::move(remote_address), received_at};
    return run_handler(*found.handler, context);
  } catch (const std::exception& e) {
    log_error("routing " + describe(request) + " failed: " + e.what());
  } catch (...) {
    log_error("routing " + describe(request) + " failed");
  }
  return error_response(http::status::internal_server_error, engine::ErrorCode::internal_error,
                        "internal server error");
}

Reply run_handler(const Handler& handler, const RequestContext& context) noexcept {
  try {
    try {
      return handler(context);
    } catch (const std::exception& e) {
      log_error("handler for " + describe(context.request) + " threw: " + e.what());
    } catch (...) {
      log_error("handler for " + describe(context.request) + " threw a non-exception");
    }
    return error_response(http::status::internal_server_error, engine::ErrorCode::internal_error,
                          "internal server error");
  } catch (...) {
    // Building the 500 itself failed (out of memory): answer without a body.
    Response res{http::status::internal_server_error, 11};
    return res;
  }
}

}  // namespace bead::server
