// Test helpers: a server on 127.0.0.1 port 0 and Beast clients whose every operation has a
// deadline (asynchronous operations driven by a private io_context with run_for), so that a
// server bug fails a test instead of hanging it.
#pragma once

#include <gtest/gtest.h>

#include <boost/asio/connect.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/write.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <chrono>
#include <memory>
#include <optional>
#include <string>
#include <thread>

#include "server/http/authenticator.hpp"
#include "server/http/http_server.hpp"
#include "server/http/router.hpp"

namespace bead::server::test {

namespace beast = boost::beast;
namespace net = boost::asio;
namespace websocket = beast::websocket;
using tcp = net::ip::tcp;
using namespace std::chrono_literals;

using ClientResponse = http::response<http::string_body>;

// Runs one asynchronous operation to completion or until the deadline.
class Driver {
 public:
  template <class Start, class Cancel>
  beast::error_code await(Start&& start, Cancel&& cancel,
                          std::chrono::milliseconds timeout = 5000ms) {
    std::optional<beast::error_code> result;
    start([&result](beast::error_code ec, auto&&...) { result = ec; });
    ioc_.restart();
    ioc_.run_for(timeout);
    if (!result) {
      cancel();
      ioc_.restart();
      ioc_.run_for(1000ms);
      return net::error::timed_out;
    }
    return *result;
  }
  // Runs handlers until `done()` or the deadline; true when done.
  template <class Done>
  bool run_until(Done&& done, std::chrono::milliseconds timeout = 5000ms) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    ioc_.restart();
    while (!done() && std::chrono::steady_clock::now() < deadline) {
      ioc_.run_one_for(deadline - std::chrono::steady_clock::now());
      if (ioc_.stopped()) ioc_.restart();
    }
    return done();
  }
  net::io_context& ioc() { return ioc_; }

 private:
  net::io_context ioc_;
};

class HttpClient {
 public:
  explicit HttpClient(std::uint16_t port) : port_(port), stream_(driver_.ioc()) {}

  beast::error_code connect() {
    const tcp::endpoint ep{net::ip::make_address("127.0.0.1"), port_};
    return driver_.await([&](auto h) { stream_.async_connect(ep, h); }, [&] { stream_.cancel(); });
  }

  beast::error_code write_raw(const std::string& data) {
    return driver_.await([&](auto h) { net::async_write(stream_, net::buffer(data), h); },
                         [&] { stream_.cancel(); });
  }

  beast::error_code read(ClientResponse& res, bool head = false) {
    http::response_parser<http::string_body> parser;
    parser.body_limit(64 * 1024 * 1024);
    parser.skip(head);
    const auto ec = driver_.await([&](auto h) { http::async_read(stream_, buffer_, parser, h); },
                                  [&] { stream_.cancel(); });
    if (!ec) res = parser.release();
    return ec;
  }

  beast::error_code send(http::request<http::string_body> req, ClientResponse& res) {
    req.set(http::field::host, "127.0.0.1");
    req.prepare_payload();
    const bool head = req.method() == http::verb::head;
    auto ec = driver_.await([&](auto h) { http::async_write(stream_, req, h); },
                            [&] { stream_.cancel(); });
    if (ec) return ec;
    return read(res, head);
  }

  // Connects if needed and sends one request; fails the test on a transport error.
  ClientResponse request(http::verb verb, const std::string& target, std::string body = {},
                         std::string content_type = "application/json") {
    if (!stream_.socket().is_open()) {
      const auto ec = connect();
      EXPECT_FALSE(ec) << ec.message();
    }
    http::request<http::string_body> req{verb, target, 11};
    if (!body.empty()) req.set(http::field::content_type, content_type);
    req.body() = std::move(body);
    ClientResponse res;
    const auto ec = send(std::move(req), res);
    EXPECT_FALSE(ec) << verb << " " << target << ": " << ec.message();
    return res;
  }

  // Writes `data` and reads the response at the same time (the server may answer before it
  // has read everything).
  beast::error_code write_and_read(const std::string& data, ClientResponse& res) {
    http::response_parser<http::string_body> parser;
    std::optional<beast::error_code> read_ec;
    bool write_done = false;
    net::async_write(stream_, net::buffer(data),
                     [&](beast::error_code, std::size_t) { write_done = true; });
    http::async_read(stream_, buffer_, parser,
                     [&](beast::error_code ec, std::size_t) { read_ec = ec; });
    const bool done = driver_.run_until([&] { return read_ec.has_value(); });
    stream_.cancel();
    driver_.run_until([&] { return write_done && read_ec.has_value(); }, 1000ms);
    if (!done) return net::error::timed_out;
    if (!*read_ec) res = parser.release();
    return *read_ec;
  }

  // Reads until the server closes the connection: true when it did within the deadline.
  bool closed_by_server() {
    char byte = 0;
    const auto ec =
        driver_.await([&](auto h) { stream_.async_read_some(net::buffer(&byte, 1), h); },
                      [&] { stream_.cancel(); }, 3000ms);
    return ec == net::error::eof || ec == net::error::connection_reset;
  }

 private:
  std::uint16_t port_;
  Driver driver_;
  beast::tcp_stream stream_;
  beast::flat_buffer buffer_;
};

class WsClient {
 public:
  explicit WsClient(std::uint16_t port) : port_(port), ws_(driver_.ioc()) {}

  // Opens the socket first, so options such as a small receive buffer apply.
  tcp::socket& socket() {
    auto& s = beast::get_lowest_layer(ws_).socket();
    if (!s.is_open()) s.open(tcp::v4());
    return s;
  }

  // Connects and performs the handshake; `response` gets the server's answer (also a
  // refusal: then the error is websocket::error::upgrade_declined).
  beast::error_code connect(const std::string& target,
                            websocket::response_type* response = nullptr) {
    socket();
    const tcp::endpoint ep{net::ip::make_address("127.0.0.1"), port_};
    auto& lowest = beast::get_lowest_layer(ws_);
    auto ec = driver_.await([&](auto h) { lowest.async_connect(ep, h); }, [&] { lowest.cancel(); });
    if (ec) return ec;
    websocket::response_type res;
    ec = driver_.await([&](auto h) { ws_.async_handshake(res, "127.0.0.1", target, h); },
                       [&] { lowest.cancel(); });
    if (response != nullptr) *response = std::move(res);
    return ec;
  }

  beast::error_code read(std::string& text, std::chrono::milliseconds timeout = 5000ms) {
    beast::flat_buffer buffer;
    auto& lowest = beast::get_lowest_layer(ws_);
    const auto ec = driver_.await([&](auto h) { ws_.async_read(buffer, h); },
                                  [&] { lowest.cancel(); }, timeout);
    if (!ec) text = beast::buffers_to_string(buffer.data());
    return ec;
  }

  beast::error_code write(const std::string& text) {
    auto& lowest = beast::get_lowest_layer(ws_);
    ws_.text(true);
    return driver_.await([&](auto h) { ws_.async_write(net::buffer(text), h); },
                         [&] { lowest.cancel(); });
  }

  beast::error_code close() {
    auto& lowest = beast::get_lowest_layer(ws_);
    return driver_.await([&](auto h) { ws_.async_close(websocket::close_code::normal, h); },
                         [&] { lowest.cancel(); });
  }

 private:
  std::uint16_t port_;
  Driver driver_;
  websocket::stream<beast::tcp_stream> ws_;
};

// Refuses everyone.
class DenyAuthenticator final : public Authenticator {
 public:
  engine::Result<Principal> authenticate(const Request&) override {
    return engine::Error{engine::ErrorCode::unauthorized, "authentication required", ""};
  }
};

// A started server on 127.0.0.1, port 0, for a router filled in beforehand.
class RunningServer {
 public:
  explicit RunningServer(Router& router, ServerConfig config = {},
                         Authenticator* authenticator = nullptr)
      : server_(with_test_defaults(std::move(config)), router,
                authenticator != nullptr ? *authenticator : open_) {
    const auto started = server_.start();
    EXPECT_TRUE(started) << (started ? "" : started.error().message);
  }
  std::uint16_t port() const { return server_.port(); }
  HttpServer& server() { return server_; }

 private:
  static ServerConfig with_test_defaults(ServerConfig config) {
    config.bind = "127.0.0.1";
    config.port = 0;
    return config;
  }
  OpenAuthenticator open_;
  HttpServer server_;
};

// Polls `condition` up to `timeout`.
template <class F>
bool eventually(F&& condition, std::chrono::milliseconds timeout = 3000ms) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    if (condition()) return true;
    std::this_thread::sleep_for(2ms);
  }
  return condition();
}

}  // namespace bead::server::test
