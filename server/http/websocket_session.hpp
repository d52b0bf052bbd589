// One WebSocket connection after the HTTP upgrade (modelled on Beast 1.74's
// example/websocket/server/chat-multi): async accept on the request already read by the
// HttpSession, a read loop that hands messages to WsHandlers::on_message, and a send queue
// with exactly one async_write in flight (the policy is described in ws_connection.hpp).
//
// A template on the stream the HttpSession hands over: PlainStream (ws://) or TlsStream
// (wss://, the TLS session already established; closing it also ends the TLS session).
//
// Timeouts: the tcp_stream's own timer is turned off and the stream uses
// websocket::stream_base::timeout::suggested(role_type::server): 30 s handshake, 300 s
// idle with keep-alive pings (a browser answers them, so a silent but healthy dashboard
// stays connected; a dead or stalled peer is closed).
#pragma once

#include <boost/asio/any_io_executor.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/websocket.hpp>
#include <cstddef>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "server/http/connection_limit.hpp"
#include "server/http/router.hpp"
#include "server/http/streams.hpp"
#include "server/http/ws_connection.hpp"

namespace bead::server {

struct WsSessionConfig {
  std::size_t send_queue_limit = 64;      // frames waiting to be written
  std::size_t message_limit = 64 * 1024;  // largest message accepted from the client
};

// Stream is PlainStream or TlsStream (the two are instantiated in websocket_session.cpp).
template <class Stream>
class WebSocketSession final : public WsConnection,
                               public std::enable_shared_from_this<WebSocketSession<Stream>> {
 public:
  // `handlers` must outlive the session (they live in the Router). The stream's executor is
  // the connection's strand. `slot`: the connection's place in the Listener's count, given
  // back when the session ends.
  WebSocketSession(Stream&& stream, const WsHandlers& handlers, RouteParams params,
                   std::optional<Principal> principal, std::string remote_address,
                   WsSessionConfig config, ConnectionSlot slot = {});
  ~WebSocketSession() override;

  // Accepts the upgrade request. Call on the socket's strand (the HttpSession does).
  void run(const Request& upgrade_request);

  void send(std::shared_ptr<const std::string> text, bool droppable) override;
  void close() override;
  std::uint64_t sent_frames() const override;
  std::uint64_t dropped_frames() const override;
  std::shared_ptr<const WsFrameCounters> counters() const override;
  const RouteParams& params() const override { return params_; }
  const std::optional<Principal>& principal() const override { return principal_; }
  const std::string& remote_address() const override { return remote_address_; }

 private:
  struct Frame {
    std::shared_ptr<const std::string> text;
    bool droppable = false;
  };
  enum class State { handshake, open, closing, ended };

  void on_accept(boost::beast::error_code ec);
  void do_read();
  void on_read(boost::beast::error_code ec, std::size_t bytes);
  void do_write();
  void on_write(boost::beast::error_code ec, std::size_t bytes);
  void on_close_sent(boost::beast::error_code ec);
  void finish();
  void kick();   // posts do_write to the strand
  void abort();  // posts a hard close of the socket to the strand

  boost::asio::any_io_executor executor_;  // the connection's strand
  boost::beast::websocket::stream<Stream> ws_;
  boost::beast::flat_buffer buffer_;
  const WsHandlers& handlers_;
  const RouteParams params_;
  const std::optional<Principal> principal_;
  const std::string remote_address_;
  const WsSessionConfig config_;
  const std::size_t queue_limit_;
  const std::shared_ptr<WsFrameCounters> counters_;

  mutable std::mutex mutex_;  // guards the members up to current_
  std::deque<Frame> queue_;
  State state_ = State::handshake;
  bool write_active_ = false;  // do_write posted, or an async_write/async_close in flight
  bool close_requested_ = false;

  // Strand only.
  Frame current_;  // the frame being written
  bool opened_ = false;
  bool close_notified_ = false;
  ConnectionSlot slot_;
};

extern template class WebSocketSession<PlainStream>;
extern template class WebSocketSession<TlsStream>;

}  // namespace bead::server
