#include "server/http/http_session.hpp"

#include <boost/asio/dispatch.hpp>
#include <boost/asio/write.hpp>
#include <boost/beast/websocket.hpp>
#include <utility>

#include "server/http/security_headers.hpp"
#include "server/http/work_pool.hpp"

namespace bead::server {

namespace beast = boost::beast;
namespace net = boost::asio;
using tcp = net::ip::tcp;

namespace {

constexpr std::chrono::seconds kDrainTime{2};
constexpr std::string_view kContinue = "HTTP/1.1 100 Continue\r\n\r\n";

bool is_http_error(const beast::error_code& ec) {
  return ec.category() == beast::error_code{http::error::bad_target}.category();
}

bool expects_continue(const Request& request) {
  const auto it = request.find(http::field::expect);
  return it != request.end() && beast::iequals(it->value(), "100-continue");
}

}  // namespace

void finalize_response(Response& response, unsigned version, bool keep_alive, bool head) {
  response.version(version);
  response.keep_alive(keep_alive);
  if (response.find(http::field::server) == response.end()) {
    response.set(http::field::server, "bead");
  }
  response.prepare_payload();
  if (head) response.body().clear();  // Content-Length still tells the size of the GET
}

template <class Stream>
HttpSession<Stream>::HttpSession(Stream&& stream, RequestDispatcher& dispatcher,
                                 const HttpSessionConfig& config, ConnectionSlot slot)
    : stream_(std::move(stream)), dispatcher_(dispatcher), config_(config), slot_(std::move(slot)) {
  beast::error_code ec;
  const auto endpoint = tcp().socket().remote_endpoint(ec);
  if (!ec) remote_address_ = endpoint.address().to_string();
}

template <class Stream>
void HttpSession<Stream>::run() {
  // Start on the connection's strand.
  if constexpr (kTls) {
    net::dispatch(stream_.get_executor(), [self = this->shared_from_this()] {
      // A client that does not complete the handshake in time is dropped.
      self->tcp().expires_after(self->config_.read_timeout);
      self->stream_.async_handshake(net::ssl::stream_base::server,
                                    beast::bind_front_handler(&HttpSession::on_handshake, self));
    });
  } else {
    net::dispatch(stream_.get_executor(),
                  beast::bind_front_handler(&HttpSession::do_read, this->shared_from_this()));
  }
}

template <class Stream>
void HttpSession<Stream>::on_handshake(beast::error_code ec) {
  // A failed handshake (a timeout, a plain HTTP request, an unknown certificate authority on
  // the client side) has nobody to answer: the connection ends with this session.
  if (ec) return;
  do_read();
}

template <class Stream>
void HttpSession<Stream>::do_read() {
  parser_.emplace();
  parser_->body_limit(config_.body_limit);
  parser_->header_limit(config_.header_limit);
  tcp().expires_after(config_.read_timeout);
  http::async_read_header(
      stream_, buffer_, *parser_,
      beast::bind_front_handler(&HttpSession::on_header, this->shared_from_this()));
}

template <class Stream>
bool HttpSession<Stream>::refuse_transfer_encoding() {
  const auto& request = parser_->get();
  const auto coding = request.find(http::field::transfer_encoding);
  if (coding == request.end()) return false;
  std::string_view value = coding->value();
  while (!value.empty() && (value.front() == ' ' || value.front() == '\t')) value.remove_prefix(1);
  while (!value.empty() && (value.back() == ' ' || value.back() == '\t')) value.remove_suffix(1);
  if (beast::iequals(value, "chunked") && request.count(http::field::transfer_encoding) == 1)
    return false;
  Response res = error_response(http::status::bad_request, engine::ErrorCode::bad_request,
                                "unsupported Transfer-Encoding: only \"chunked\" is accepted");
  finalize_response(res, 11, false, false);
  write(std::move(res), true);
  return true;
}

template <class Stream>
void HttpSession<Stream>::on_header(beast::error_code ec, std::size_t) {
  if (ec) return fail_read(ec);
  if (refuse_transfer_encoding()) return;
  if (parser_->is_done()) return handle_request();
  if (expects_continue(parser_->get())) {
    tcp().expires_after(config_.read_timeout);
    net::async_write(
        stream_, net::buffer(kContinue.data(), kContinue.size()),
        beast::bind_front_handler(&HttpSession::on_continue_sent, this->shared_from_this()));
    return;
  }
  read_body();
}

template <class Stream>
void HttpSession<Stream>::on_continue_sent(beast::error_code ec, std::size_t) {
  if (ec) return;
  read_body();
}

template <class Stream>
void HttpSession<Stream>::read_body() {
  tcp().expires_after(config_.read_timeout);
  http::async_read(stream_, buffer_, *parser_,
                   beast::bind_front_handler(&HttpSession::on_read, this->shared_from_this()));
}

template <class Stream>
void HttpSession<Stream>::on_read(beast::error_code ec, std::size_t) {
  if (ec) return fail_read(ec);
  handle_request();
}

template <class Stream>
void HttpSession<Stream>::fail_read(beast::error_code ec) {
  if (ec == http::error::end_of_stream) return do_close();
  if (!is_http_error(ec)) return;  // timeout, reset, aborted: nobody to answer
  Response res;
  if (ec == http::error::body_limit) {
    res = error_response(
        http::status::payload_too_large, engine::ErrorCode::body_too_large,
        "the request body is larger than " + std::to_string(config_.body_limit) + " bytes");
  } else if (ec == http::error::header_limit) {
    res = error_response(
        http::status::request_header_fields_too_large, engine::ErrorCode::header_too_large,
        "the request header is larger than " + std::to_string(config_.header_limit) + " bytes");
  } else if (ec == http::error::partial_message) {
    return;  // the client went away mid-request
  } else {
    res = error_response(http::status::bad_request, engine::ErrorCode::bad_request,
                         "malformed HTTP request: " + ec.message());
  }
  finalize_response(res, 11, false, false);
  write(std::move(res), true);
}

template <class Stream>
void HttpSession<Stream>::handle_request() {
  auto request = std::make_shared<const Request>(parser_->release());
  auto self = this->shared_from_this();
  // The answer may come from another thread (the work pool): back onto this connection's strand.
  if (beast::websocket::is_upgrade(*request)) {
    dispatcher_.upgrade(request, remote_address_,
                        [self, request](RequestDispatcher::Upgrade upgrade) mutable {
                          net::post(self->stream_.get_executor(),
                                    [self, request, upgrade = std::move(upgrade)]() mutable {
                                      self->on_upgrade(request, std::move(upgrade));
                                    });
                        });
    return;
  }
  dispatcher_.handle(request, remote_address_, [self, request](Reply reply) mutable {
    net::post(self->stream_.get_executor(), [self, request, reply = std::move(reply)]() mutable {
      self->on_reply(request, std::move(reply));
    });
  });
}

template <class Stream>
void HttpSession<Stream>::on_upgrade(std::shared_ptr<const Request> request,
                                     RequestDispatcher::Upgrade upgrade) {
  if (upgrade.refusal || upgrade.handlers == nullptr) {
    Response res = upgrade.refusal
                       ? std::move(*upgrade.refusal)
                       : error_response(http::status::not_found, engine::ErrorCode::not_found,
                                        "no WebSocket endpoint here");
    finalize_response(res, request->version(), false, false);
    write(std::move(res), true);
    return;
  }
  // The WebSocket session takes over the stream (and the strand it runs on).
  auto ws = [&] {
    if constexpr (kTls) {
      return std::make_shared<WebSocketSession<Stream>>(
          std::move(stream_), *upgrade.handlers, std::move(upgrade.params),
          std::move(upgrade.principal), remote_address_, config_.websocket, std::move(slot_));
    } else {
      return std::make_shared<WebSocketSession<Stream>>(
          PlainStream{stream_.release_socket()}, *upgrade.handlers, std::move(upgrade.params),
          std::move(upgrade.principal), remote_address_, config_.websocket, std::move(slot_));
    }
  }();
  ws->run(*request);
}

template <class Stream>
void HttpSession<Stream>::on_reply(std::shared_ptr<const Request> request, Reply reply) {
  const bool keep_alive = request->keep_alive();
  const bool head = request->method() == http::verb::head;
  if (reply.stream && !head) return write_stream(std::move(reply), request->version(), keep_alive);
  if (reply.stream) {
    // HEAD of a streamed answer: its header only; its length is not known before it is made.
    Response res = std::move(reply);
    res.version(request->version());
    res.keep_alive(keep_alive);
    res.erase(http::field::content_length);
    if (res.find(http::field::server) == res.end()) res.set(http::field::server, "bead");
    res.body().clear();
    write(std::move(res), !keep_alive);
    return;
  }
  Response res = std::move(reply);
  finalize_response(res, request->version(), keep_alive, head);
  write(std::move(res), !keep_alive);
}

template <class Stream>
void HttpSession<Stream>::write_stream(Reply&& reply, unsigned version, bool keep_alive) {
  body_stream_ = std::move(reply.stream);
  chunked_.emplace(reply.result(), version);
  for (const auto& field : reply.base()) chunked_->insert(field.name_string(), field.value());
  if (chunked_->find(http::field::server) == chunked_->end())
    chunked_->set(http::field::server, "bead");
  add_security_headers(chunked_->base(), kTls);
  // HTTP/1.0 knows no chunks: the body then ends where the connection does.
  const bool chunks = version >= 11;
  if (!chunks) keep_alive = false;
  chunked_->keep_alive(keep_alive);
  chunked_->chunked(chunks);
  chunked_->body().data = nullptr;
  chunked_->body().more = true;
  serializer_.emplace(*chunked_);
  close_after_stream_ = !keep_alive;
  tcp().expires_after(config_.read_timeout);
  http::async_write_header(
      stream_, *serializer_,
      beast::bind_front_handler(&HttpSession::on_stream_write, this->shared_from_this()));
}

template <class Stream>
void HttpSession<Stream>::on_stream_write(beast::error_code ec, std::size_t) {
  if (ec == http::error::need_buffer) ec = {};
  if (ec) return;  // the client went away: the stream goes with this session
  if (serializer_->is_done()) {
    serializer_.reset();
    chunked_.reset();
    body_stream_.reset();
    chunk_ = {};
    if (close_after_stream_) return do_close();
    return do_read();
  }
  do_next_chunk();
}

template <class Stream>
void HttpSession<Stream>::do_next_chunk() {
  if (config_.pool == nullptr) return send_chunk(make_chunk());
  auto self = this->shared_from_this();
  const bool queued = config_.pool->try_post([self] {
    auto more = self->make_chunk();
    net::post(self->stream_.get_executor(),
              [self, more = std::move(more)]() mutable { self->send_chunk(std::move(more)); });
  });
  if (!queued)
    send_chunk(
        engine::Error{engine::ErrorCode::busy, "the work pool is full: the download is cut", ""});
}

template <class Stream>
engine::Result<bool> HttpSession<Stream>::make_chunk() {
  chunk_.clear();
  try {
    return body_stream_->next(chunk_);
  } catch (const std::exception& e) {
    return engine::Error{engine::ErrorCode::internal_error, e.what(), ""};
  } catch (...) {
    return engine::Error{engine::ErrorCode::internal_error, "the export failed", ""};
  }
}

template <class Stream>
void HttpSession<Stream>::send_chunk(engine::Result<bool> more) {
  if (!more) {
    // Too late for an error status: cut the transfer so the download is seen as incomplete.
    log_error("streamed response cut: " + more.error().message);
    beast::error_code ignored;
    tcp().socket().shutdown(tcp::socket::shutdown_both, ignored);
    tcp().socket().close(ignored);
    return;
  }
  auto& body = chunked_->body();
  body.data = chunk_.empty() ? nullptr : chunk_.data();
  body.size = chunk_.size();
  body.more = *more;
  tcp().expires_after(config_.read_timeout);
  http::async_write(
      stream_, *serializer_,
      beast::bind_front_handler(&HttpSession::on_stream_write, this->shared_from_this()));
}

template <class Stream>
void HttpSession<Stream>::write(Response&& response, bool close) {
  response_ = std::move(response);
  add_security_headers(response_.base(), kTls);
  tcp().expires_after(config_.read_timeout);
  http::async_write(
      stream_, response_,
      beast::bind_front_handler(&HttpSession::on_write, this->shared_from_this(), close));
}

template <class Stream>
void HttpSession<Stream>::on_write(bool close, beast::error_code ec, std::size_t) {
  if (ec) return;
  response_ = {};
  if (close) return do_close();
  do_read();
}

template <class Stream>
void HttpSession<Stream>::do_close() {
  // One deadline for the whole ending (the TLS shutdown and the drain).
  tcp().expires_after(kDrainTime);
  if constexpr (kTls) {
    // Send close_notify and wait for the client's (asio's async_shutdown reads until then).
    stream_.async_shutdown(
        beast::bind_front_handler(&HttpSession::on_shutdown, this->shared_from_this()));
  } else {
    on_shutdown({});
  }
}

template <class Stream>
void HttpSession<Stream>::on_shutdown(beast::error_code) {
  // Whatever the TLS shutdown's outcome (a client that answers close_notify, or one that
  // closes the socket, or one that keeps sending), end like a plain connection: half-close
  // and read and discard what the client still sends (the rest of a refused body) until it
  // closes, so that closing our end does not reset the connection before it has read the
  // answer.
  beast::error_code ec;
  tcp().socket().shutdown(tcp::socket::shutdown_send, ec);
  if (ec) return;
  do_drain();
}

template <class Stream>
void HttpSession<Stream>::do_drain() {
  tcp().async_read_some(
      net::buffer(drain_buffer_),
      beast::bind_front_handler(&HttpSession::on_drain, this->shared_from_this()));
}

template <class Stream>
void HttpSession<Stream>::on_drain(beast::error_code ec, std::size_t) {
  if (ec) return;
  do_drain();
}

template class HttpSession<PlainStream>;
template class HttpSession<TlsStream>;

}  // namespace bead::server
