// The authentication seam. The server asks the Authenticator about every request under /api
// but the public routes (Router::add_public: the login) and every WebSocket upgrade under /ws
// (never about other routes such as /healthz, nor about static files); when it refuses, the
// request is answered with its error and no handler runs. The Principal it returns reaches handlers
// in RequestContext::principal and WebSocket handlers through WsConnection::principal().
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "engine/core/result.hpp"
#include "server/http/http_types.hpp"

namespace bead::server {

struct Principal {
  std::string user;          // the username; "display:<display id>" for a patient screen
  std::string role;          // "admin" | "therapist" | "display" (a patient screen)
  std::int64_t user_id = 0;  // users.id; 0 for no stored user (a patient screen)
  std::string token_id;      // names the login token (not the secret); "" when none
  // A patient screen (server/auth/display_registry.hpp): the one session it may show, and the
  // display's id. 0 and "" for every other principal.
  std::int64_t display_session_id = 0;
  std::string display_id{};
};

class Authenticator {
 public:
  virtual ~Authenticator() = default;
  // Called concurrently from every io thread: implementations must be thread-safe. An Error
  // refuses the request: "unauthorized" is answered 401 with WWW-Authenticate: Bearer,
  // "forbidden" 403, other codes as status_for (server/http/error_reply.hpp) maps them. Throwing
  // is answered as a 500.
  virtual engine::Result<Principal> authenticate(const Request& request) = 0;

  // How recent a check from memory must be. `current`: as recent as authenticate() would
  // accept without the database. `for_stopping`: any check of this token in this process that
  // nothing since has revoked, within the token's idle time: for stop and E-STOP, which only
  // ever make the robot safer and must not wait for the database.
  enum class Recency { current, for_stopping };
  // Decides from memory only, never waiting for the database or a lock held across I/O:
  // nullopt when it cannot decide without them. Thread-safe.
  virtual std::optional<engine::Result<Principal>> authenticate_from_memory(const Request&,
                                                                            Recency) {
    return std::nullopt;
  }
};

// Everyone is {"local", "admin"}: for tests of the HTTP layer that are not about accounts.
class OpenAuthenticator final : public Authenticator {
 public:
  engine::Result<Principal> authenticate(const Request&) override {
    return Principal{"local", "admin", 0, ""};
  }
  std::optional<engine::Result<Principal>> authenticate_from_memory(const Request& request,
                                                                    Recency) override {
    return authenticate(request);
  }
};

}  // namespace bead::server
