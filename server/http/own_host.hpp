// Whether a request's Host names this server, for the WebSocket's own-origin check: a page of
// another site whose name resolves to this machine (DNS rebinding) sends its own name as both
// Origin and Host, and must not pass as "our own origin". Ours are IP literals, "localhost", the
// machine's host name, and the names given (`bead serve --public-host`, the hosts of
// --allowed-origin).
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace bead::server {

// `host` is the Host header's value ("clinic.example:8080", "[::1]:8080", "10.0.0.5").
bool host_is_ours(std::string_view host, const std::vector<std::string>& names);

// The host name of an origin ("https://clinic.example:8443" -> "clinic.example"); "" when none.
std::string origin_host(std::string_view origin);

}  // namespace bead::server
