// One accepted WebSocket connection as the routes see it (implemented by WebSocketSession).
//
// Sending: send() may be called from any thread (io threads, the telemetry pump). It never
// blocks on the network: the frame goes into a bounded per-connection queue (default 64
// frames, ServerConfig::ws_send_queue_limit) and exactly one async_write is in flight per
// socket. When the queue is full the OLDEST droppable frame is dropped (or the new frame,
// if it is droppable and everything queued is not) and counted in dropped_frames();
// non-droppable frames are never dropped. A client so far behind that non-droppable frames
// alone fill 16x the queue limit is disconnected. Frames sent after the connection ended
// are ignored (not counted).
//
// Lifetime: the hub and the routes should hold std::weak_ptr<WsConnection> (the hub does);
// a strong reference kept after on_close keeps the socket object alive and must not outlive
// the HttpServer.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "server/http/authenticator.hpp"
#include "server/http/http_types.hpp"

namespace bead::server {

// Counters of one connection, shared so that they survive it (WsHub keeps totals with them).
struct WsFrameCounters {
  std::atomic<std::uint64_t> sent{0};     // frames completely written to the socket
  std::atomic<std::uint64_t> dropped{0};  // droppable frames discarded by the queue policy
  std::atomic<bool> finished{false};      // the connection has ended
};

class WsConnection {
 public:
  virtual ~WsConnection() = default;

  // Queues a text frame (see above). Thread-safe, never blocks on I/O.
  virtual void send(std::shared_ptr<const std::string> text, bool droppable) = 0;
  // Convenience for one-off frames (replies, hello): never droppable.
  void send_text(std::string text) {
    send(std::make_shared<const std::string>(std::move(text)), false);
  }
  // Sends the frames already queued, then a normal close frame. Thread-safe; idempotent.
  virtual void close() = 0;

  virtual std::uint64_t sent_frames() const = 0;
  virtual std::uint64_t dropped_frames() const = 0;
  virtual std::shared_ptr<const WsFrameCounters> counters() const = 0;

  // The route parameters of the upgrade request ("/ws/sessions/{id}" -> path["id"]).
  virtual const RouteParams& params() const = 0;
  // Who opened the connection (from the Authenticator).
  virtual const std::optional<Principal>& principal() const = 0;
  // The peer's IP address, e.g. "127.0.0.1".
  virtual const std::string& remote_address() const = 0;
};

}  // namespace bead::server
