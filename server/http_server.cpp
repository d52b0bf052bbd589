#include "server/http_server.hpp"

#include <algorithm>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/signal_set.hpp>
#include <boost/asio/ssl/context.hpp>
#include <csignal>
#include <exception>
#include <stdexcept>
#include <string>
#include <utility>

#include "engine/core/thread_name.hpp"
#include "server/http_session.hpp"
#include "server/listener.hpp"
#include "server/route_helpers.hpp"
#include "server/static_files.hpp"
#include "server/tls_context.hpp"

namespace bead::server {

namespace beast = boost::beast;
namespace net = boost::asio;
using tcp = net::ip::tcp;

namespace {

enum class Area { api, ws, other, malformed };

Area area_of(std::string_view target) {
  const auto segments = split_path(split_target(target).first);
  if (!segments) return Area::malformed;
  if (segments->empty()) return Area::other;
  if ((*segments)[0] == "api") return Area::api;
  if ((*segments)[0] == "ws") return Area::ws;
  return Area::other;
}

Response refusal(const engine::Error& error) {
  if (error.code == "unauthorized") {
    auto res = error_response(http::status::unauthorized, error.code, error.message);
    res.set(http::field::www_authenticate, "Bearer");
    return res;
  }
  if (error.code == "forbidden")
    return error_response(http::status::forbidden, error.code, error.message, error.field);
  return error_reply(error);
}

Response internal_error() {
  return error_response(http::status::internal_server_error, "internal_error",
                        "internal server error");
}

Response bad_path() {
  return error_response(http::status::bad_request, "bad_request",
                        "malformed percent-encoding in the request path");
}

std::string describe(const Request& request) {
  return std::string{request.method_string()} + " " + std::string{request.target()};
}

}  // namespace

class HttpServer::Dispatcher final : public RequestDispatcher {
 public:
  Dispatcher(Router& router, Authenticator& authenticator, std::string web_root,
             HttpMetrics* metrics)
      : router_(router),
        authenticator_(authenticator),
        static_files_(std::move(web_root)),
        metrics_(metrics) {}

  Reply handle(const Request& request, const std::string& remote_address) override {
    std::string route = "unmatched";  // the route pattern, for the metrics
    Reply reply = answer(request, remote_address, route);
    if (metrics_ != nullptr)
      metrics_->record(request.method_string(), route, static_cast<int>(reply.result_int()));
    return reply;
  }

  Reply answer(const Request& request, const std::string& remote_address, std::string& route) {
    const auto received_at = std::chrono::steady_clock::now();
    try {
      switch (area_of(request.target())) {
        case Area::malformed:
          return bad_path();
        case Area::api: {
          auto match = router_.match(request.method(), request.target());
          if (match.status == Router::MatchStatus::found) route = match.pattern;
          if (match.is_public)
            return router_.dispatch(request, std::move(match), std::nullopt, remote_address,
                                    received_at);
          auto principal = authenticator_.authenticate(request);
          if (!principal) return refusal(principal.error());
          return router_.dispatch(request, std::move(match), *std::move(principal), remote_address,
                                  received_at);
        }
        case Area::ws: {
          const auto ws = router_.match_websocket(request.target());
          if (ws.handlers == nullptr) {
            return error_response(
                http::status::not_found, "not_found",
                "no WebSocket endpoint at " + std::string{split_target(request.target()).first});
          }
          route = ws.pattern;
          auto res = error_response(http::status::upgrade_required, "upgrade_required",
                                    "this endpoint takes a WebSocket upgrade");
          res.set(http::field::upgrade, "websocket");
          res.set(http::field::connection, "Upgrade");
          return res;
        }
        case Area::other:
          break;
      }
      auto match = router_.match(request.method(), request.target());
      if (match.status != Router::MatchStatus::not_found) {
        if (match.status == Router::MatchStatus::found) route = match.pattern;
        return router_.dispatch(request, std::move(match), std::nullopt, remote_address,
                                received_at);
      }
      route = "static";
      return static_files_.serve(request);
    } catch (const std::exception& e) {
      log_error("handling " + describe(request) + " failed: " + e.what());
    } catch (...) {
      log_error("handling " + describe(request) + " failed");
    }
    return internal_error();
  }

  Upgrade upgrade(const Request& request, const std::string& remote_address) override {
    std::string route = "unmatched";
    Upgrade result = decide_upgrade(request, remote_address, route);
    if (metrics_ != nullptr) {
      const int status = result.refusal ? static_cast<int>(result.refusal->result_int()) : 101;
      metrics_->record(request.method_string(), route, status);
    }
    return result;
  }

  Upgrade decide_upgrade(const Request& request, const std::string& remote_address,
                         std::string& route) {
    Upgrade result;
    try {
      const auto area = area_of(request.target());
      if (area == Area::malformed) {
        result.refusal = bad_path();
        return result;
      }
      auto match = area == Area::ws ? router_.match_websocket(request.target()) : Router::WsMatch{};
      if (match.handlers == nullptr) {
        result.refusal = error_response(
            http::status::not_found, "not_found",
            "no WebSocket endpoint at " + std::string{split_target(request.target()).first});
        return result;
      }
      route = match.pattern;
      auto principal = authenticator_.authenticate(request);
      if (!principal) {
        result.refusal = refusal(principal.error());
        return result;
      }
      if (match.handlers->accept) {
        const RequestContext context{request, match.params, *principal, remote_address,
                                     std::chrono::steady_clock::now()};
        if (auto refusal = match.handlers->accept(context)) {
          result.refusal = std::move(refusal);
          return result;
        }
      }
      result.handlers = match.handlers;
      result.params = std::move(match.params);
      result.principal = *std::move(principal);
      return result;
    } catch (const std::exception& e) {
      log_error("WebSocket upgrade " + describe(request) + " failed: " + e.what());
    } catch (...) {
      log_error("WebSocket upgrade " + describe(request) + " failed");
    }
    result = Upgrade{};
    result.refusal = internal_error();
    return result;
  }

 private:
  Router& router_;
  Authenticator& authenticator_;
  StaticFiles static_files_;
  HttpMetrics* metrics_;
};

HttpServer::HttpServer(ServerConfig config, Router& router, Authenticator& authenticator)
    : config_(std::move(config)),
      dispatcher_(
          std::make_unique<Dispatcher>(router, authenticator, config_.web_root, config_.metrics)),
      ioc_(std::make_unique<net::io_context>(std::max(1, config_.threads))) {}

HttpServer::~HttpServer() {
  stop();
  join_threads();
  listener_.reset();
  // Pending handlers (and the sessions they own) go with the io_context, before the
  // dispatcher they refer to.
  ioc_.reset();
}

engine::Status HttpServer::start() {
  std::lock_guard lock{mutex_};
  if (started_) return engine::Error{"already_started", "the server was already started", ""};
  if (tls()) {
    // Before listening: a bad certificate or key is a startup error.
    auto context = make_tls_context(config_.tls_cert_file, config_.tls_key_file);
    if (!context) return context.error();
    tls_context_ = std::move(*context);
  }

  tcp::endpoint endpoint;
  beast::error_code ec;
  const auto address = net::ip::make_address(config_.bind, ec);
  if (!ec) {
    endpoint = tcp::endpoint{address, config_.port};
  } else {
    tcp::resolver resolver{*ioc_};
    const auto results =
        resolver.resolve(config_.bind, std::to_string(config_.port), tcp::resolver::passive, ec);
    if (ec || results.empty()) {
      return engine::Error{"listen_failed",
                           "cannot listen on " + config_.bind + ":" + std::to_string(config_.port) +
                               ": " + (ec ? ec.message() : std::string{"no such address"}),
                           ""};
    }
    endpoint = results.begin()->endpoint();
  }

  HttpSessionConfig session;
  session.body_limit = config_.body_limit;
  session.header_limit = config_.header_limit;
  session.read_timeout = config_.read_timeout;
  session.websocket.send_queue_limit = config_.ws_send_queue_limit;
  session.websocket.message_limit = config_.ws_message_limit;
  session.max_connections_per_client = config_.max_connections_per_client;

  try {
    listener_ = std::make_shared<Listener>(*ioc_, endpoint, *dispatcher_, session,
                                           tls_context_.get(), config_.metrics);
  } catch (const std::exception& e) {
    return engine::Error{"listen_failed", e.what(), ""};
  }
  port_.store(listener_->port());
  listener_->run();

  const int n = std::max(1, config_.threads);
  threads_.reserve(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    threads_.emplace_back([this, i] {
      engine::name_this_thread("bead-io" + std::to_string(i));
      for (;;) {
        try {
          ioc_->run();
          return;
        } catch (const std::exception& e) {
          log_error(std::string{"io thread caught: "} + e.what());
        } catch (...) {
          log_error("io thread caught a non-exception");
        }
      }
    });
  }
  started_ = true;
  return engine::Ok{};
}

std::uint16_t HttpServer::port() const {
  return port_.load();
}

void HttpServer::stop() {
  {
    std::lock_guard lock{mutex_};
    if (!started_ || stopped_) return;
    stopped_ = true;
  }
  listener_->stop();
  ioc_->stop();
  const auto self = std::this_thread::get_id();
  const bool on_io_thread = std::any_of(threads_.begin(), threads_.end(),
                                        [&](const std::thread& t) { return t.get_id() == self; });
  if (!on_io_thread) join_threads();
}

void HttpServer::join_threads() {
  std::lock_guard lock{join_mutex_};
  for (auto& t : threads_) {
    if (t.joinable() && t.get_id() != std::this_thread::get_id()) t.join();
  }
  // No io thread runs any more: release the port now rather than in the destructor.
  const bool all_joined = std::none_of(threads_.begin(), threads_.end(),
                                       [](const std::thread& t) { return t.joinable(); });
  if (all_joined && listener_) listener_->close();
}

engine::Status HttpServer::run() {
  bool started = false;
  {
    std::lock_guard lock{mutex_};
    started = started_;
  }
  if (!started) {
    if (auto status = start(); !status) return status;
  }
  net::signal_set signals{*ioc_, SIGINT, SIGTERM};
  signals.async_wait([this](beast::error_code ec, int) {
    if (!ec) {
      std::lock_guard lock{mutex_};
      stopped_ = true;
      ioc_->stop();
    }
  });
  join_threads();
  beast::error_code ignored;
  signals.cancel(ignored);
  return engine::Ok{};
}

}  // namespace bead::server
