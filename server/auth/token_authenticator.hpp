// The Authenticator of `bead serve` (issue 8): a login token from `Authorization: Bearer
// <token>` (API clients), or from the HttpOnly, SameSite=Strict cookie `bead_token` set at
// login (the dashboard). With the cookie, every request other than GET and HEAD must also carry
// `X-CSRF-Token: <csrf_token of the login>` (403 "forbidden" otherwise): a page of another site
// cannot read it, so it cannot forge a state-changing request with the user's cookie.
//
// A patient screen's token (server/auth/display_registry.hpp) comes the same ways: as Bearer, or
// from the HttpOnly, SameSite=Strict cookie `bead_display` set by POST /api/displays/exchange
// (a browser's WebSocket upgrade cannot set a header). It needs no CSRF token: a patient screen
// changes nothing over HTTP (the access policy lets it read its session's display view only).
// With both cookies, `bead_display` is taken first on a patient screen's own endpoints
// (GET /api/sessions/{id}/display, the WebSocket /ws/sessions/{id}/patient), `bead_token`
// first everywhere else.
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include "server/auth/auth_service.hpp"
#include "server/http/authenticator.hpp"

namespace bead::server {

inline constexpr std::string_view kTokenCookie = "bead_token";
inline constexpr std::string_view kCsrfHeader = "X-CSRF-Token";
inline constexpr std::string_view kDisplayCookie = "bead_display";

class TokenAuthenticator final : public Authenticator {
 public:
  explicit TokenAuthenticator(AuthService& auth) : auth_(auth) {}
  engine::Result<Principal> authenticate(const Request& request) override;
  std::optional<engine::Result<Principal>> authenticate_from_memory(const Request& request,
                                                                    Recency recency) override;

 private:
  // The token's check (CSRF included) with `lookup` giving the token's principal.
  template <class Lookup>
  engine::Result<Principal> check(const Request& request, Lookup lookup);

  AuthService& auth_;
};

struct PresentedToken {
  std::string token;
  bool from_cookie = false;
};

// The token a request presents (the Authorization header first, then the cookies as above);
// nullopt when none. "unauthorized" when an Authorization header is not of the Bearer scheme.
engine::Result<std::optional<PresentedToken>> presented_token(const Request& request);

// The value of cookie `name` in the request's Cookie headers; nullopt when absent.
std::optional<std::string> cookie_value(const Request& request, std::string_view name);

// Whether the request target is one of a patient screen's own endpoints (see above).
bool is_display_endpoint(std::string_view target);

}  // namespace bead::server
