// Accepts TCP connections (modelled on Beast 1.74's example/advanced/server listener): each
// accepted socket gets its own strand, TCP_NODELAY and an HttpSession: a TlsHttpSession when
// the listener has a TLS context (every connection is then TLS), else a PlainHttpSession.
// A client address with HttpSessionConfig::max_connections_per_client connections open already
// has a further one closed at once, unanswered (a TLS handshake first would cost more than the
// refusal saves), and counted in HttpMetrics.
#pragma once

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/ssl/context.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/beast/core.hpp>
#include <cstdint>
#include <memory>

#include "server/http/connection_limit.hpp"
#include "server/http/http_metrics.hpp"
#include "server/http/http_session.hpp"

namespace bead::server {

class Listener : public std::enable_shared_from_this<Listener> {
 public:
  // Opens, binds and listens. Throws std::runtime_error naming the address when it cannot
  // (e.g. "cannot listen on 127.0.0.1:8080: Address already in use"). `tls`, when set, must
  // outlive every session (HttpServer destroys its io_context first); so must `metrics`
  // (refused connections), when set.
  Listener(boost::asio::io_context& ioc, const boost::asio::ip::tcp::endpoint& endpoint,
           RequestDispatcher& dispatcher, HttpSessionConfig config,
           boost::asio::ssl::context* tls = nullptr, HttpMetrics* metrics = nullptr);

  void run();    // starts accepting
  void stop();   // closes the acceptor on its strand (thread-safe, while io threads run)
  void close();  // closes the acceptor at once: only when no io thread runs
  std::uint16_t port() const { return port_; }

 private:
  void do_accept();
  void on_accept(boost::beast::error_code ec, boost::asio::ip::tcp::socket socket);

  boost::asio::io_context& ioc_;
  boost::asio::ip::tcp::acceptor acceptor_;
  boost::asio::steady_timer retry_timer_;  // back-off after an accept error (e.g. EMFILE)
  RequestDispatcher& dispatcher_;
  const HttpSessionConfig config_;
  boost::asio::ssl::context* const tls_;
  HttpMetrics* const metrics_;
  ConnectionLimit connections_;
  std::uint16_t port_ = 0;
};

}  // namespace bead::server
