// The authentication seam. The server asks the Authenticator about every request under /api
// and every WebSocket upgrade under /ws (never about other routes such as /healthz, nor about
// static files); when it returns nothing the request is answered 401 {"error": {"code":
// "unauthorized", ...}} and no handler runs. The Principal it returns reaches handlers in
// RequestContext::principal and WebSocket handlers through WsConnection::principal().
#pragma once

#include <optional>
#include <string>

#include "server/http_types.hpp"

namespace bead::server {

struct Principal {
  std::string user;
  std::string role;  // "admin" | "therapist"
};

class Authenticator {
 public:
  virtual ~Authenticator() = default;
  // Called concurrently from every io thread: implementations must be thread-safe.
  // Throwing is answered as a 500.
  virtual std::optional<Principal> authenticate(const Request& request) = 0;
};

// Everyone is {"local", "admin"}: the server is open (bound to loopback) until the security
// issue brings real accounts and tokens.
class OpenAuthenticator final : public Authenticator {
 public:
  std::optional<Principal> authenticate(const Request&) override {
    return Principal{"local", "admin"};
  }
};

}  // namespace bead::server
