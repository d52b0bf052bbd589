#include "server/auth/token_authenticator.hpp"

#include <sodium.h>

#include <boost/beast/core/string.hpp>
#include <initializer_list>

namespace bead::server {

using engine::Error;
using engine::Result;

namespace {

std::string_view trim(std::string_view text) {
  while (!text.empty() && (text.front() == ' ' || text.front() == '\t')) text.remove_prefix(1);
  while (!text.empty() && (text.back() == ' ' || text.back() == '\t')) text.remove_suffix(1);
  return text;
}

bool safe_method(http::verb verb) {
  return verb == http::verb::get || verb == http::verb::head;
}

bool equal_secrets(std::string_view a, std::string_view b) {
  return a.size() == b.size() && sodium_memcmp(a.data(), b.data(), a.size()) == 0;
}

}  // namespace

std::optional<std::string> cookie_value(const Request& request, std::string_view name) {
  const auto [first, last] = request.equal_range(http::field::cookie);
  for (auto field = first; field != last; ++field) {
    std::string_view rest = field->value();
    while (!rest.empty()) {
      const auto semicolon = rest.find(';');
      const std::string_view pair = trim(rest.substr(0, semicolon));
      rest = semicolon == std::string_view::npos ? std::string_view{} : rest.substr(semicolon + 1);
      const auto equals = pair.find('=');
      if (equals == std::string_view::npos) continue;
      if (trim(pair.substr(0, equals)) == name) return std::string(trim(pair.substr(equals + 1)));
    }
  }
  return std::nullopt;
}

bool is_display_endpoint(std::string_view target) {
  const std::string_view path = target.substr(0, target.find('?'));
  // "/api/sessions/<id>/display" or "/ws/sessions/<id>/patient", <id> one segment.
  const auto one_segment_between = [&](std::string_view prefix, std::string_view suffix) {
    if (path.size() <= prefix.size() + suffix.size()) return false;
    if (path.substr(0, prefix.size()) != prefix) return false;
    if (path.substr(path.size() - suffix.size()) != suffix) return false;
    const std::string_view id =
        path.substr(prefix.size(), path.size() - prefix.size() - suffix.size());
    return id.find('/') == std::string_view::npos;
  };
  return one_segment_between("/api/sessions/", "/display") ||
         one_segment_between("/ws/sessions/", "/patient");
}

Result<std::optional<PresentedToken>> presented_token(const Request& request) {
  const auto header = request.find(http::field::authorization);
  if (header != request.end()) {
    const std::string_view value = trim(header->value());
    constexpr std::string_view kScheme = "bearer ";
    if (value.size() <= kScheme.size() ||
        !boost::beast::iequals(value.substr(0, kScheme.size()), kScheme)) {
      return Error{engine::ErrorCode::unauthorized,
                   "the Authorization header must be \"Bearer <token>\"", ""};
    }
    return std::optional<PresentedToken>{
        PresentedToken{std::string(trim(value.substr(kScheme.size()))), false}};
  }
  const bool display_first = is_display_endpoint(request.target());
  for (const std::string_view name : {display_first ? kDisplayCookie : kTokenCookie,
                                      display_first ? kTokenCookie : kDisplayCookie}) {
    if (auto cookie = cookie_value(request, name))
      return std::optional<PresentedToken>{PresentedToken{std::move(*cookie), true}};
  }
  return std::optional<PresentedToken>{};
}

Result<Principal> TokenAuthenticator::authenticate(const Request& request) {
  return check(request, [&](const std::string& token) { return auth_.authenticate(token); });
}

std::optional<Result<Principal>> TokenAuthenticator::authenticate_from_memory(
    const Request& request, Recency recency) {
  bool undecided = false;
  auto decided = check(request, [&](const std::string& token) -> Result<Principal> {
    if (auto known = auth_.authenticate_from_memory(token, recency)) return *known;
    undecided = true;
    return Error{engine::ErrorCode::unauthorized, "", ""};
  });
  if (undecided) return std::nullopt;
  return decided;
}

template <class Lookup>
Result<Principal> TokenAuthenticator::check(const Request& request, Lookup lookup) {
  auto presented = presented_token(request);
  if (!presented) return presented.error();
  if (!*presented) {
    return Error{engine::ErrorCode::unauthorized,
                 "authentication required: log in with POST /api/auth/login and send "
                 "\"Authorization: Bearer <token>\"",
                 ""};
  }
  auto principal = lookup((*presented)->token);
  if (!principal) return principal.error();
  principal->token_id = token_id_for((*presented)->token);
  // A patient screen changes nothing over HTTP (the access policy): no CSRF token to check.
  if ((*presented)->from_cookie && !safe_method(request.method()) &&
      principal->display_id.empty()) {
    const auto csrf = request.find(kCsrfHeader);
    if (csrf == request.end() ||
        !equal_secrets(trim(csrf->value()), csrf_token_for((*presented)->token))) {
      return Error{engine::ErrorCode::forbidden,
                   "a request authenticated by the login cookie needs the header X-CSRF-Token "
                   "with the csrf_token of the login",
                   std::string(kCsrfHeader)};
    }
  }
  return principal;
}

}  // namespace bead::server
