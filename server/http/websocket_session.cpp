#include "server/http/websocket_session.hpp"

#include <algorithm>
#include <boost/asio/post.hpp>
#include <exception>
#include <utility>

namespace bead::server {

namespace beast = boost::beast;
namespace websocket = beast::websocket;
namespace net = boost::asio;

namespace {

// Non-droppable frames alone may fill this many times the queue limit before the client
// is considered dead and disconnected.
constexpr std::size_t kHardLimitFactor = 16;

template <class F>
void guarded(std::string_view what, F&& f) {
  try {
    f();
  } catch (const std::exception& e) {
    log_error(std::string{what} + " threw: " + e.what());
  } catch (...) {
    log_error(std::string{what} + " threw a non-exception");
  }
}

}  // namespace

template <class Stream>
WebSocketSession<Stream>::WebSocketSession(Stream&& stream, const WsHandlers& handlers,
                                           RouteParams params, std::optional<Principal> principal,
                                           std::string remote_address, WsSessionConfig config,
                                           ConnectionSlot slot)
    : executor_(stream.get_executor()),
      ws_(std::move(stream)),
      handlers_(handlers),
      params_(std::move(params)),
      principal_(std::move(principal)),
      remote_address_(std::move(remote_address)),
      config_(config),
      queue_limit_(std::max<std::size_t>(1, config.send_queue_limit)),
      counters_(std::make_shared<WsFrameCounters>()),
      slot_(std::move(slot)) {}

template <class Stream>
WebSocketSession<Stream>::~WebSocketSession() {
  counters_->finished.store(true);
}

template <class Stream>
void WebSocketSession<Stream>::run(const Request& upgrade_request) {
  // The HTTP layer's timer is off for good; the websocket stream times out by itself.
  beast::get_lowest_layer(ws_).expires_never();
  ws_.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
  ws_.set_option(websocket::stream_base::decorator(
      [](websocket::response_type& res) { res.set(http::field::server, "bead"); }));
  ws_.read_message_max(config_.message_limit);
  ws_.text(true);
  ws_.async_accept(upgrade_request, beast::bind_front_handler(&WebSocketSession::on_accept,
                                                              this->shared_from_this()));
}

template <class Stream>
void WebSocketSession<Stream>::on_accept(beast::error_code ec) {
  if (ec) {
    std::lock_guard lock{mutex_};
    state_ = State::ended;
    return;
  }
  bool start = false;
  {
    std::lock_guard lock{mutex_};
    state_ = State::open;
    if (!queue_.empty() && !write_active_) {
      write_active_ = true;
      start = true;
    }
  }
  if (start) kick();
  opened_ = true;
  if (handlers_.on_open) {
    bool ok = false;
    auto self = this->shared_from_this();
    guarded("WebSocket on_open", [&] {
      handlers_.on_open(self, params_);
      ok = true;
    });
    if (!ok) close();
  }
  do_read();
}

template <class Stream>
void WebSocketSession<Stream>::do_read() {
  ws_.async_read(buffer_,
                 beast::bind_front_handler(&WebSocketSession::on_read, this->shared_from_this()));
}

template <class Stream>
void WebSocketSession<Stream>::on_read(beast::error_code ec, std::size_t) {
  if (ec) {
    finish();
    return;
  }
  const std::string message = beast::buffers_to_string(buffer_.data());
  buffer_.consume(buffer_.size());
  if (handlers_.on_message) {
    auto self = this->shared_from_this();
    guarded("WebSocket on_message", [&] { handlers_.on_message(self, message); });
  }
  do_read();
}

template <class Stream>
void WebSocketSession<Stream>::finish() {
  {
    std::lock_guard lock{mutex_};
    state_ = State::ended;
    queue_.clear();
  }
  slot_.reset();  // the connection is over, though a live view may still hold this object
  if (opened_ && !close_notified_) {
    close_notified_ = true;
    if (handlers_.on_close) {
      auto self = this->shared_from_this();
      guarded("WebSocket on_close", [&] { handlers_.on_close(self); });
    }
  }
}

template <class Stream>
void WebSocketSession<Stream>::send(std::shared_ptr<const std::string> text, bool droppable) {
  if (!text) return;
  enum class Then { nothing, kick, abort } then = Then::nothing;
  {
    std::lock_guard lock{mutex_};
    if (state_ == State::ended || state_ == State::closing || close_requested_) return;
    if (queue_.size() >= queue_limit_) {
      const auto oldest =
          std::find_if(queue_.begin(), queue_.end(), [](const Frame& f) { return f.droppable; });
      if (oldest != queue_.end()) {
        queue_.erase(oldest);
        counters_->dropped.fetch_add(1);
      } else if (droppable) {
        counters_->dropped.fetch_add(1);
        return;
      } else if (queue_.size() >= queue_limit_ * kHardLimitFactor) {
        queue_.clear();
        state_ = State::ended;
        then = Then::abort;
      }
    }
    if (then != Then::abort) {
      queue_.push_back(Frame{std::move(text), droppable});
      if (state_ == State::open && !write_active_) {
        write_active_ = true;
        then = Then::kick;
      }
    }
  }
  if (then == Then::kick) {
    kick();
  } else if (then == Then::abort) {
    log_error("closing WebSocket client " + remote_address_ + ": it stopped reading");
    abort();
  }
}

template <class Stream>
void WebSocketSession<Stream>::kick() {
  net::post(executor_, [self = this->shared_from_this()] { self->do_write(); });
}

template <class Stream>
void WebSocketSession<Stream>::abort() {
  net::post(executor_,
            [self = this->shared_from_this()] { beast::get_lowest_layer(self->ws_).close(); });
}

template <class Stream>
void WebSocketSession<Stream>::close() {
  bool start = false;
  {
    std::lock_guard lock{mutex_};
    if (state_ == State::ended || close_requested_) return;
    close_requested_ = true;
    if (state_ == State::open && !write_active_) {
      write_active_ = true;
      start = true;
    }
  }
  if (start) kick();
}

template <class Stream>
void WebSocketSession<Stream>::do_write() {
  std::unique_lock lock{mutex_};
  if (state_ != State::open) {
    write_active_ = false;
    return;
  }
  if (!queue_.empty()) {
    current_ = std::move(queue_.front());
    queue_.pop_front();
    lock.unlock();
    ws_.async_write(
        net::buffer(*current_.text),
        beast::bind_front_handler(&WebSocketSession::on_write, this->shared_from_this()));
    return;
  }
  if (close_requested_) {
    state_ = State::closing;  // write_active_ stays set: nothing more is written
    lock.unlock();
    ws_.async_close(
        websocket::close_code::normal,
        beast::bind_front_handler(&WebSocketSession::on_close_sent, this->shared_from_this()));
    return;
  }
  write_active_ = false;
}

template <class Stream>
void WebSocketSession<Stream>::on_write(beast::error_code ec, std::size_t) {
  current_ = Frame{};
  if (ec) {
    {
      std::lock_guard lock{mutex_};
      write_active_ = false;
      state_ = State::ended;
      queue_.clear();
    }
    // Make sure the read loop ends too, so on_close runs.
    beast::get_lowest_layer(ws_).close();
    return;
  }
  counters_->sent.fetch_add(1);
  do_write();
}

template <class Stream>
void WebSocketSession<Stream>::on_close_sent(beast::error_code ec) {
  // The read loop ends when the peer answers the close frame (or on timeout).
  if (ec) beast::get_lowest_layer(ws_).close();
}

template <class Stream>
std::uint64_t WebSocketSession<Stream>::sent_frames() const {
  return counters_->sent.load();
}

template <class Stream>
std::uint64_t WebSocketSession<Stream>::dropped_frames() const {
  return counters_->dropped.load();
}

template <class Stream>
std::shared_ptr<const WsFrameCounters> WebSocketSession<Stream>::counters() const {
  return counters_;
}

template class WebSocketSession<PlainStream>;
template class WebSocketSession<TlsStream>;

}  // namespace bead::server
