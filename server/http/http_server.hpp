// The HTTP + WebSocket server: a listener, `threads` io threads, and the request flow
//
//   /api, /api/...   Authenticator -> 401 unauthorized, or Router::dispatch (404/405/500);
//                    on the work pool, but for RouteThread::io routes (router.hpp)
//   /ws/... upgrade  WebSocket route -> 404 | Authenticator -> 401 | WsHandlers::accept
//                    -> its refusal, or the WebSocket session (non-upgrade: 426)
//   anything else    a Router route (not authenticated: /healthz), else static files
//                    from web_root (GET/HEAD), else 404
//
// The first path segment is compared after percent-decoding, so "/%61pi/..." is /api.
//
// TLS: with tls_cert_file and tls_key_file set, every connection is TLS (https://, wss://;
// TLS 1.2 or later, no compression); with neither, every connection is plain.
#pragma once

#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "engine/core/result.hpp"
#include "server/http/authenticator.hpp"
#include "server/http/http_metrics.hpp"
#include "server/http/router.hpp"
#include "server/http/work_pool.hpp"

namespace boost::asio {
class io_context;
namespace ssl {
class context;
}
}  // namespace boost::asio

namespace bead::server {

class Listener;

struct ServerConfig {
  std::string bind = "127.0.0.1";            // address (or host name) to listen on
  std::uint16_t port = 8080;                 // 0: an ephemeral port, see HttpServer::port()
  std::string web_root;                      // static files; empty: none
  std::size_t body_limit = 1024 * 1024;      // larger bodies: 413 body_too_large
  std::uint32_t header_limit = 16 * 1024;    // larger headers: 431 header_too_large
  std::chrono::seconds read_timeout{30};     // per request read / response write; keep-alive idle
  int threads = 2;                           // io threads (at least 1)
  std::size_t ws_send_queue_limit = 64;      // frames queued per WebSocket connection
  std::size_t ws_message_limit = 64 * 1024;  // largest message accepted from a client
  // Open connections per client address; more are closed at once. 0: no limit.
  std::size_t max_connections_per_client = 64;
  std::string tls_cert_file;  // PEM certificate chain (the server's first); empty: no TLS
  std::string tls_key_file;   // PEM private key of that certificate (not encrypted)
  // Counts every answered request by route pattern and status (GET /metrics); null: none.
  HttpMetrics* metrics = nullptr;
  // Where handlers that may wait run (server/http/work_pool.hpp), and the lane of RouteThread::io
  // requests whose token must be looked up; null: the server makes its own (from `work`, and
  // 2 threads). The server shuts both down when it is destroyed.
  WorkPool* pool = nullptr;
  WorkPool* urgent_pool = nullptr;
  WorkPoolConfig work;
};

class HttpServer {
 public:
  // `router` and `authenticator` must outlive the server; register every route before
  // start().
  HttpServer(ServerConfig config, Router& router, Authenticator& authenticator);
  ~HttpServer();  // stop()
  HttpServer(const HttpServer&) = delete;
  HttpServer& operator=(const HttpServer&) = delete;

  // Binds, listens and starts the io threads; returns at once. An Error with code
  // "listen_failed" and a message naming the address when it cannot listen (e.g. "cannot
  // listen on 127.0.0.1:8080 (bind): Address already in use"); "already_started" when
  // called twice (a stopped server cannot be restarted); "tls_failed" and a message naming
  // the file when the TLS certificate or key cannot be read or used, or naming the missing
  // setting when only one of the two is set (then nothing listens).
  engine::Status start();
  // The bound port (the ephemeral one for port 0); 0 before start().
  std::uint16_t port() const;
  // Stops accepting, stops the io threads and joins them (open connections are cut).
  // Idempotent and thread-safe; called from a handler it only requests the stop (the
  // thread calling run() or the destructor joins).
  void stop();
  // start() unless started, then blocks until stop() is called from another thread or the
  // process gets SIGINT or SIGTERM; returns after the io threads have been joined (or the
  // error of start()).
  engine::Status run();

  const ServerConfig& config() const { return config_; }
  bool tls() const { return !config_.tls_cert_file.empty() || !config_.tls_key_file.empty(); }

 private:
  class Dispatcher;
  void join_threads();

  ServerConfig config_;
  std::unique_ptr<WorkPool> own_pool_;
  std::unique_ptr<WorkPool> own_urgent_;
  WorkPool* pool_;
  WorkPool* urgent_;
  std::unique_ptr<Dispatcher> dispatcher_;
  std::shared_ptr<boost::asio::ssl::context> tls_context_;  // set by start() for TLS
  std::unique_ptr<boost::asio::io_context> ioc_;
  std::shared_ptr<Listener> listener_;
  std::vector<std::thread> threads_;
  std::atomic<std::uint16_t> port_{0};

  std::mutex mutex_;  // guards started_, stopped_
  bool started_ = false;
  bool stopped_ = false;
  std::mutex join_mutex_;
};

}  // namespace bead::server
