// Topic-based fan-out of WebSocket frames: topic (a session id) -> the connections that
// watch it. Holds only weak references: a connection that has gone is pruned on the next
// publish or count. Thread-safe (one mutex; publish copies the live subscribers and calls
// WsConnection::send outside the lock, and send never blocks on I/O). Meant for the
// telemetry pump and the io threads, never for the control tick.
#pragma once

#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <unordered_map>
#include <vector>

#include "server/http/ws_connection.hpp"

namespace bead::server {

class WsHub {
 public:
  // Adds the connection to the topic (again subscribing the same one is a no-op).
  void subscribe(std::int64_t topic, const std::shared_ptr<WsConnection>& connection);
  // Removes the connection from the topic (no-op when not subscribed).
  void unsubscribe(std::int64_t topic, const WsConnection& connection);
  // Removes the connection from every topic (e.g. in on_close).
  void unsubscribe_all(const WsConnection& connection);

  // Hands the frame to every live subscriber of the topic (see WsConnection::send for
  // droppable); returns how many connections got it.
  std::size_t publish(std::int64_t topic, std::shared_ptr<const std::string> frame, bool droppable);

  // Live subscribers of the topic.
  std::size_t subscriber_count(std::int64_t topic);
  // Connections subscribed to some topic at some time that have not ended yet.
  std::size_t open_connections() const;
  // Frames sent / dropped, summed over every connection ever subscribed here (connections
  // that have ended included).
  std::uint64_t frames_sent() const;
  std::uint64_t frames_dropped() const;

 private:
  struct Entry {
    std::weak_ptr<WsConnection> connection;
    const WsConnection* key = nullptr;
  };
  void track_locked(const std::shared_ptr<WsConnection>& connection);
  void prune_locked(std::vector<Entry>& entries);
  void fold_locked() const;

  mutable std::mutex mutex_;
  std::unordered_map<std::int64_t, std::vector<Entry>> topics_;
  // Counters of every connection seen; those of ended (destroyed) connections are folded
  // into retired_* on access.
  mutable std::vector<std::shared_ptr<const WsFrameCounters>> counters_;
  mutable std::uint64_t retired_sent_ = 0;
  mutable std::uint64_t retired_dropped_ = 0;
};

}  // namespace bead::server
