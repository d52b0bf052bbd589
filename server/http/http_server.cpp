#include "server/http/http_server.hpp"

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
#include "server/http/error_reply.hpp"
#include "server/http/http_session.hpp"
#include "server/http/internal_error.hpp"
#include "server/http/listener.hpp"
#include "server/http/request_id.hpp"
#include "server/http/static_files.hpp"
#include "server/http/tls_context.hpp"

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
  if (error.code == engine::ErrorCode::unauthorized) {
    auto res = error_response(http::status::unauthorized, error.code, error.message);
    res.set(http::field::www_authenticate, "Bearer");
    return res;
  }
  if (error.code == engine::ErrorCode::forbidden)
    return error_response(http::status::forbidden, error.code, error.message, error.field);
  return error_reply(error);
}

Response internal_error() {
  return error_response(http::status::internal_server_error, engine::ErrorCode::internal_error,
                        "internal server error");
}

Response bad_path() {
  return error_response(http::status::bad_request, engine::ErrorCode::bad_request,
                        "malformed percent-encoding in the request path");
}

std::string describe(const Request& request) {
  return std::string{request.method_string()} + " " + std::string{request.target()};
}

Response busy() {
  auto res = error_response(http::status::service_unavailable, engine::ErrorCode::busy,
                            "the server is busy with other requests; try again in a moment");
  res.set(http::field::retry_after, "1");
  return res;
}

}  // namespace

// The request flow of http_server.hpp. What may wait (the database, the disk, rendering) runs on
// the work pool; on the io thread runs only what never waits: the routing, the answers that need
// nothing (404, 405, 426), the dashboard's files (held in memory), and RouteThread::io routes
// authenticated from memory.
class HttpServer::Dispatcher final : public RequestDispatcher {
 public:
  Dispatcher(Router& router, Authenticator& authenticator, std::string web_root,
             HttpMetrics* metrics, WorkPool& pool, WorkPool& urgent)
      : router_(router),
        authenticator_(authenticator),
        static_files_(std::move(web_root)),
        metrics_(metrics),
        pool_(pool),
        urgent_(urgent) {}

  void handle(std::shared_ptr<const Request> request, const std::string& remote_address,
              ReplyHandler done) override {
    auto job = std::make_shared<Job>();
    job->received_at = std::chrono::steady_clock::now();
    job->request = std::move(request);
    job->remote_address = remote_address;
    job->done = std::move(done);
    job->request_id = next_request_id();
    guarded(job, [&] { start(job); });
  }

  void upgrade(std::shared_ptr<const Request> request, const std::string& remote_address,
               UpgradeHandler done) override {
    // Authenticating and the endpoint's checks read the database: on the pool.
    auto task = [this, request, remote_address, done] {
      std::string route = "unmatched";
      Upgrade result = decide_upgrade(*request, remote_address, route);
      record(*request, route,
             result.refusal ? static_cast<int>(result.refusal->result_int()) : 101);
      done(std::move(result));
    };
    if (!pool_.try_post(task)) {
      Upgrade refused;
      refused.refusal = busy();
      record(*request, "unmatched", 503);
      done(std::move(refused));
    }
  }

 private:
  struct Job {
    std::shared_ptr<const Request> request;
    std::string remote_address;
    std::chrono::steady_clock::time_point received_at;
    std::string request_id;
    std::string route = "unmatched";  // the route pattern, for the metrics
    ReplyHandler done;
    Router::Match match;
    std::optional<RequestContext> context;  // once the route is found and the caller known
  };
  using JobPtr = std::shared_ptr<Job>;

  void start(const JobPtr& job) {
    const Request& request = *job->request;
    switch (area_of(request.target())) {
      case Area::malformed:
        return finish(job, bad_path());
      case Area::ws: {
        const auto ws = router_.match_websocket(request.target());
        if (ws.handlers == nullptr) {
          return finish(job, error_response(http::status::not_found, engine::ErrorCode::not_found,
                                            "no WebSocket endpoint at " +
                                                std::string{split_target(request.target()).first}));
        }
        job->route = ws.pattern;
        auto res =
            error_response(http::status::upgrade_required, engine::ErrorCode::upgrade_required,
                           "this endpoint takes a WebSocket upgrade");
        res.set(http::field::upgrade, "websocket");
        res.set(http::field::connection, "Upgrade");
        return finish(job, std::move(res));
      }
      case Area::api: {
        job->match = router_.match(request.method(), request.target());
        if (job->match.status == Router::MatchStatus::found) job->route = job->match.pattern;
        if (job->match.status == Router::MatchStatus::found && !job->match.is_public &&
            job->match.thread == RouteThread::io) {
          auto known = authenticator_.authenticate_from_memory(
              request, Authenticator::Recency::for_stopping);
          if (!known) return on_pool(job, urgent_);  // only the database can tell
          if (!*known) return finish(job, refusal(known->error()));
          job->context.emplace(RequestContext{request, job->match.params, **known,
                                              job->remote_address, job->received_at});
          return answer(job, run_handler(*job->match.handler, *job->context));
        }
        return on_pool(job, pool_);
      }
      case Area::other:
        break;
    }
    job->match = router_.match(request.method(), request.target());
    if (job->match.status == Router::MatchStatus::not_found) {
      job->route = "static";
      return finish(job, static_files_.serve(request));  // from memory
    }
    if (job->match.status == Router::MatchStatus::found) {
      job->route = job->match.pattern;
      if (job->match.thread == RouteThread::io) {
        job->context.emplace(RequestContext{request, job->match.params, std::nullopt,
                                            job->remote_address, job->received_at});
        return answer(job, run_handler(*job->match.handler, *job->context));
      }
    }
    on_pool(job, pool_);
  }

  void on_pool(const JobPtr& job, WorkPool& pool) {
    if (!pool.try_post([this, job] { run(job); })) finish(job, busy());
  }

  // Runs `part` of a job's handling; an exception is logged and answered 500.
  template <class Part>
  void guarded(const JobPtr& job, Part&& part) {
    try {
      part();
    } catch (const std::exception& e) {
      log_error("handling " + describe(*job->request) + " failed: " + e.what());
      finish(job, internal_error());
    } catch (...) {
      log_error("handling " + describe(*job->request) + " failed");
      finish(job, internal_error());
    }
  }

  // On a pool thread: the whole request.
  void run(const JobPtr& job) {
    guarded(job, [&] {
      const Request& request = *job->request;
      if (area_of(request.target()) == Area::api) {
        if (job->match.status == Router::MatchStatus::found && job->match.is_public) {
          job->context.emplace(RequestContext{request, job->match.params, std::nullopt,
                                              job->remote_address, job->received_at});
          return finish(job, complete(job, run_handler(*job->match.handler, *job->context)));
        }
        auto principal = authenticator_.authenticate(request);
        if (!principal) return finish(job, refusal(principal.error()));
        if (job->match.status != Router::MatchStatus::found)
          return finish(job, router_.dispatch(request, std::move(job->match), *principal,
                                              job->remote_address, job->received_at));
        job->context.emplace(RequestContext{request, job->match.params, *std::move(principal),
                                            job->remote_address, job->received_at});
        return finish(job, complete(job, run_handler(*job->match.handler, *job->context)));
      }
      if (job->match.status == Router::MatchStatus::found) {
        job->context.emplace(RequestContext{request, job->match.params, std::nullopt,
                                            job->remote_address, job->received_at});
        return finish(job, complete(job, run_handler(*job->match.handler, *job->context)));
      }
      if (job->match.status == Router::MatchStatus::method_not_allowed)
        return finish(job, router_.dispatch(request, std::move(job->match), std::nullopt,
                                            job->remote_address, job->received_at));
      job->route = "static";
      finish(job, static_files_.serve(request));
    });
  }

  // On the io thread: a reply, or its rest on the pool.
  void answer(const JobPtr& job, Reply reply) {
    if (!reply.later) return finish(job, std::move(reply));
    auto later = std::move(reply.later);
    if (!pool_.try_post([this, job, later = std::move(later)]() mutable {
          finish(job, complete(job, run_later(later, *job->context)));
        }))
      finish(job, busy());
  }

  // On a pool thread: runs what the handler deferred, if anything, until there is an answer.
  static Reply complete(const JobPtr& job, Reply reply) {
    while (reply.later) {
      auto later = std::move(reply.later);
      reply = run_later(later, *job->context);
    }
    return reply;
  }

  static Reply run_later(const LaterHandler& later, const RequestContext& context) {
    return run_handler([&later](const RequestContext& c) { return later(c); }, context);
  }

  void finish(const JobPtr& job, Reply reply) {
    const Request& request = *job->request;
    reply = without_internal_detail(std::move(reply), job->request_id, request.method_string(),
                                    request.target());
    reply.set("X-Request-Id", job->request_id);
    record(request, job->route, static_cast<int>(reply.result_int()));
    job->done(std::move(reply));
  }

  void record(const Request& request, const std::string& route, int status) {
    if (metrics_ != nullptr) metrics_->record(request.method_string(), route, status);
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
            http::status::not_found, engine::ErrorCode::not_found,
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

  Router& router_;
  Authenticator& authenticator_;
  StaticFiles static_files_;
  HttpMetrics* metrics_;
  WorkPool& pool_;
  WorkPool& urgent_;
};

HttpServer::HttpServer(ServerConfig config, Router& router, Authenticator& authenticator)
    : config_(std::move(config)),
      own_pool_(config_.pool == nullptr ? std::make_unique<WorkPool>(config_.work) : nullptr),
      own_urgent_(config_.urgent_pool == nullptr
                      ? std::make_unique<WorkPool>(WorkPoolConfig{2, 256, "bead-urgent", 0})
                      : nullptr),
      pool_(config_.pool != nullptr ? config_.pool : own_pool_.get()),
      urgent_(config_.urgent_pool != nullptr ? config_.urgent_pool : own_urgent_.get()),
      dispatcher_(std::make_unique<Dispatcher>(router, authenticator, config_.web_root,
                                               config_.metrics, *pool_, *urgent_)),
      ioc_(std::make_unique<net::io_context>(std::max(1, config_.threads))) {}

HttpServer::~HttpServer() {
  stop();
  join_threads();
  // No task may outlive the dispatcher it calls back into: their answers go nowhere now.
  pool_->shutdown();
  urgent_->shutdown();
  listener_.reset();
  // Pending handlers (and the sessions they own) go with the io_context, before the
  // dispatcher they refer to.
  ioc_.reset();
}

engine::Status HttpServer::start() {
  std::lock_guard lock{mutex_};
  if (started_)
    return engine::Error{engine::ErrorCode::already_started, "the server was already started", ""};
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
      return engine::Error{engine::ErrorCode::listen_failed,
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
  session.pool = pool_;
  session.max_connections_per_client = config_.max_connections_per_client;

  try {
    listener_ = std::make_shared<Listener>(*ioc_, endpoint, *dispatcher_, session,
                                           tls_context_.get(), config_.metrics);
  } catch (const std::exception& e) {
    return engine::Error{engine::ErrorCode::listen_failed, e.what(), ""};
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
