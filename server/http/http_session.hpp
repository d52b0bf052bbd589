// One HTTP connection (modelled on Beast 1.74's example/advanced/server and, for the two
// kinds of stream, example/advanced/server-flex): reads one request at a time through an
// http::request_parser with the body and header limits, answers it, keeps the connection
// alive when the client wants it, and hands the stream to a WebSocketSession on an upgrade.
// No pipelining: the next request is read after the answer has been written.
//
// The session is a template on its stream: PlainHttpSession over a beast::tcp_stream, and
// TlsHttpSession over a beast::ssl_stream<beast::tcp_stream>, which first performs the TLS
// handshake (under the read_timeout: a client that never completes it is dropped) and ends
// with a TLS shutdown (close_notify, under a timeout) instead of a TCP half-close.
//
// Limits: an over-limit body is answered 413 body_too_large and an over-limit header 431
// header_too_large, a malformed request 400 bad_request (all JSON errors, then the
// connection is closed after a short drain so the client sees the answer). Every read and
// write has the read_timeout (an idle keep-alive connection is closed after it).
// "Expect: 100-continue" is honoured. Every response gets server/http/security_headers.hpp's
// headers as it is written.
#pragma once

#include <array>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <type_traits>

#include "server/http/connection_limit.hpp"
#include "server/http/http_types.hpp"
#include "server/http/router.hpp"
#include "server/http/streams.hpp"
#include "server/http/websocket_session.hpp"

namespace bead::server {

class WorkPool;

struct HttpSessionConfig {
  std::uint64_t body_limit = 1024 * 1024;
  std::uint32_t header_limit = 16 * 1024;
  std::chrono::seconds read_timeout{30};
  WsSessionConfig websocket;
  // Where a streamed body's pieces are made (they read the database); null: on the io thread.
  WorkPool* pool = nullptr;
  // Open connections (HTTP or WebSocket) per client address; more are closed at once by the
  // Listener. 0: no limit.
  std::size_t max_connections_per_client = 64;
};

// What a session asks the server about each request (implemented by HttpServer).
class RequestDispatcher {
 public:
  virtual ~RequestDispatcher() = default;

  // Answers a plain HTTP request by calling `done` exactly once, at once or later from another
  // thread (the work pool). Must not throw.
  using ReplyHandler = std::function<void(Reply)>;
  virtual void handle(std::shared_ptr<const Request> request, const std::string& remote_address,
                      ReplyHandler done) = 0;

  struct Upgrade {
    std::optional<Response> refusal;       // set: answer this instead of upgrading
    const WsHandlers* handlers = nullptr;  // set when accepted
    RouteParams params;
    std::optional<Principal> principal;
  };
  // Decides a WebSocket upgrade request, calling `done` exactly once like handle(). Must not
  // throw.
  using UpgradeHandler = std::function<void(Upgrade)>;
  virtual void upgrade(std::shared_ptr<const Request> request, const std::string& remote_address,
                       UpgradeHandler done) = 0;
};

// Fills in what every response carries: the request's HTTP version, keep-alive, the Server
// header and Content-Length; for HEAD the body is removed after Content-Length was set.
void finalize_response(Response& response, unsigned version, bool keep_alive, bool head);

// Stream is PlainStream or TlsStream (the two are instantiated in http_session.cpp).
template <class Stream>
class HttpSession : public std::enable_shared_from_this<HttpSession<Stream>> {
 public:
  // `dispatcher` must outlive every session (HttpServer destroys its io_context first).
  // The stream's executor must be the connection's strand. `slot` is the connection's place
  // in the Listener's ConnectionLimit, handed on to a WebSocketSession on an upgrade.
  HttpSession(Stream&& stream, RequestDispatcher& dispatcher, const HttpSessionConfig& config,
              ConnectionSlot slot = {});

  void run();

 private:
  static constexpr bool kTls = std::is_same_v<Stream, TlsStream>;

  void on_handshake(boost::beast::error_code ec);
  void do_read();
  void on_header(boost::beast::error_code ec, std::size_t bytes);
  void on_continue_sent(boost::beast::error_code ec, std::size_t bytes);
  void read_body();
  void on_read(boost::beast::error_code ec, std::size_t bytes);
  // Answers a read error with a JSON error, or just ends the connection.
  void fail_read(boost::beast::error_code ec);
  // Refuses a Transfer-Encoding other than "chunked" alone (RFC 9112 section 6.3): such a
  // body cannot be framed, so the connection is closed after the 400. True when refused.
  bool refuse_transfer_encoding();
  void handle_request();
  void on_reply(std::shared_ptr<const Request> request, Reply reply);
  void on_upgrade(std::shared_ptr<const Request> request, RequestDispatcher::Upgrade upgrade);
  void write(Response&& response, bool close);
  // A Reply with a body stream: the header, then one chunk per BodyStream::next().
  void write_stream(Reply&& reply, unsigned version, bool keep_alive);
  void on_stream_write(boost::beast::error_code ec, std::size_t bytes);
  void do_next_chunk();
  engine::Result<bool> make_chunk();  // any thread; only while no write is in flight
  void send_chunk(engine::Result<bool> more);
  void on_write(bool close, boost::beast::error_code ec, std::size_t bytes);
  void do_close();
  void do_drain();
  void on_drain(boost::beast::error_code ec, std::size_t bytes);
  void on_shutdown(boost::beast::error_code ec);
  boost::beast::tcp_stream& tcp() { return boost::beast::get_lowest_layer(stream_); }

  Stream stream_;
  boost::beast::flat_buffer buffer_;
  std::optional<boost::beast::http::request_parser<boost::beast::http::string_body>> parser_;
  Response response_;
  std::shared_ptr<BodyStream> body_stream_;
  std::optional<http::response<http::buffer_body>> chunked_;
  std::optional<http::response_serializer<http::buffer_body>> serializer_;
  std::string chunk_;
  bool close_after_stream_ = false;
  RequestDispatcher& dispatcher_;
  const HttpSessionConfig config_;
  std::string remote_address_;
  ConnectionSlot slot_;
  std::array<char, 4096> drain_buffer_{};
};

using PlainHttpSession = HttpSession<PlainStream>;
using TlsHttpSession = HttpSession<TlsStream>;

extern template class HttpSession<PlainStream>;
extern template class HttpSession<TlsStream>;

}  // namespace bead::server
