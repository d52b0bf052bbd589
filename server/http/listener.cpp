#include "server/http/listener.hpp"

#include <boost/asio/post.hpp>
#include <boost/asio/strand.hpp>
#include <chrono>
#include <optional>
#include <stdexcept>
#include <string>

namespace bead::server {

namespace beast = boost::beast;
namespace net = boost::asio;
using tcp = net::ip::tcp;

namespace {

std::string describe(const tcp::endpoint& endpoint) {
  const auto address = endpoint.address();
  std::string text = address.is_v6() ? "[" + address.to_string() + "]" : address.to_string();
  return text + ":" + std::to_string(endpoint.port());
}

}  // namespace

Listener::Listener(net::io_context& ioc, const tcp::endpoint& endpoint,
                   RequestDispatcher& dispatcher, HttpSessionConfig config, net::ssl::context* tls,
                   HttpMetrics* metrics)
    : ioc_(ioc),
      acceptor_(net::make_strand(ioc)),
      retry_timer_(acceptor_.get_executor()),
      dispatcher_(dispatcher),
      config_(config),
      tls_(tls),
      metrics_(metrics),
      connections_(config_.max_connections_per_client) {
  beast::error_code ec;
  const auto check = [&](const char* step) {
    if (ec) {
      throw std::runtime_error("cannot listen on " + describe(endpoint) + " (" + step +
                               "): " + ec.message());
    }
  };
  acceptor_.open(endpoint.protocol(), ec);
  check("open");
  acceptor_.set_option(net::socket_base::reuse_address(true), ec);
  check("set_option");
  acceptor_.bind(endpoint, ec);
  check("bind");
  acceptor_.listen(net::socket_base::max_listen_connections, ec);
  check("listen");
  port_ = acceptor_.local_endpoint(ec).port();
  check("local_endpoint");
}

void Listener::run() {
  net::post(acceptor_.get_executor(),
            beast::bind_front_handler(&Listener::do_accept, shared_from_this()));
}

void Listener::stop() {
  net::post(acceptor_.get_executor(), [self = shared_from_this()] {
    beast::error_code ec;
    self->acceptor_.close(ec);
    self->retry_timer_.cancel();
  });
}

void Listener::close() {
  beast::error_code ec;
  acceptor_.close(ec);
  retry_timer_.cancel();
}

void Listener::do_accept() {
  if (!acceptor_.is_open()) return;
  // Each connection gets its own strand, so its handlers never run concurrently.
  acceptor_.async_accept(net::make_strand(ioc_),
                         beast::bind_front_handler(&Listener::on_accept, shared_from_this()));
}

void Listener::on_accept(beast::error_code ec, tcp::socket socket) {
  if (ec == net::error::operation_aborted || !acceptor_.is_open()) return;
  if (ec) {
    // Out of descriptors and the like: wait a little instead of spinning.
    log_error("accept failed: " + ec.message());
    retry_timer_.expires_after(std::chrono::milliseconds(100));
    retry_timer_.async_wait([self = shared_from_this()](beast::error_code wait_ec) {
      if (!wait_ec) self->do_accept();
    });
    return;
  }
  beast::error_code option_ec;
  const auto peer = socket.remote_endpoint(option_ec);
  std::optional<ConnectionSlot> slot;
  if (!option_ec) slot = connections_.acquire(peer.address());
  if (!slot) {
    // Gone already, or one connection too many for this client.
    if (!option_ec && metrics_ != nullptr) metrics_->connection_refused();
    socket.close(option_ec);
    return do_accept();
  }
  socket.set_option(tcp::no_delay(true), option_ec);
  if (tls_ != nullptr) {
    std::make_shared<TlsHttpSession>(TlsStream{std::move(socket), *tls_}, dispatcher_, config_,
                                     *std::move(slot))
        ->run();
  } else {
    std::make_shared<PlainHttpSession>(PlainStream{std::move(socket)}, dispatcher_, config_,
                                       *std::move(slot))
        ->run();
  }
  do_accept();
}

}  // namespace bead::server
