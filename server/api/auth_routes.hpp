#pragma once

#include "server/auth/auth_service.hpp"
#include "server/http/router.hpp"

namespace bead::server {

struct AuthRoutesConfig {
  bool secure_cookie = false;  // TLS: the login cookie gets the Secure attribute
};

// POST /api/auth/login (public), /api/auth/logout, GET /api/auth/me, POST /api/auth/password;
// the admin routes GET/POST /api/users, POST /api/users/{username}/password and
// /api/users/{username}/disable, GET /api/audit (docs/api.md "Accounts"). The admin check is
// server/access_policy's.
void add_auth_routes(Router& router, AuthService& auth, const AuthRoutesConfig& config = {});

}  // namespace bead::server
