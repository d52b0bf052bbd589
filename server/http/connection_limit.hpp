// At most N open connections per client address, so that one client cannot hold every
// connection (and descriptor) the server has. The Listener asks for a slot for each accepted
// connection and closes the connection at once when there is none; the slot goes with the
// connection (its HttpSession, then the WebSocketSession it may become) and gives its place
// back when that ends. Thread-safe: one mutex, taken when a connection starts and ends.
// Addresses are compared exactly (an IPv6 client's every address counts on its own).
#pragma once

#include <boost/asio/ip/address.hpp>
#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>

namespace bead::server {

class ConnectionSlot;

class ConnectionLimit {
 public:
  // `per_client` 0: no limit (every connection is still counted).
  explicit ConnectionLimit(std::size_t per_client);

  // A slot for one more connection from `address`; nullopt when `address` has `per_client`
  // open already (the refusal is counted).
  std::optional<ConnectionSlot> acquire(const boost::asio::ip::address& address);

  std::size_t open(const boost::asio::ip::address& address) const;  // connections now
  std::uint64_t refused() const;                                    // since the start

  struct Counts;  // shared with the slots, which may outlive this object

 private:
  std::shared_ptr<Counts> counts_;
};

// One open connection's place; empty when default-made or moved from. Movable, not copyable.
class ConnectionSlot {
 public:
  ConnectionSlot() = default;
  ConnectionSlot(ConnectionSlot&& other) noexcept;
  ConnectionSlot& operator=(ConnectionSlot&& other) noexcept;
  ConnectionSlot(const ConnectionSlot&) = delete;
  ConnectionSlot& operator=(const ConnectionSlot&) = delete;
  ~ConnectionSlot() { reset(); }

  void reset();  // gives the place back (again: nothing)

 private:
  friend class ConnectionLimit;
  ConnectionSlot(std::shared_ptr<ConnectionLimit::Counts> counts, boost::asio::ip::address address);

  std::shared_ptr<ConnectionLimit::Counts> counts_;
  boost::asio::ip::address address_;
};

}  // namespace bead::server
