// The headers that tell a browser how to treat Bead's responses, decided here and nowhere else
// (docs/api.md "Security headers"):
//   every response       X-Content-Type-Options: nosniff, Referrer-Policy: same-origin
//   under TLS            Strict-Transport-Security: max-age=31536000
//   HTML and SVG         a Content-Security-Policy with frame-ancestors 'none': the one the
//                        producer set (the dashboard's pages, page_policy()), else
//                        kDocumentPolicy (no script at all: the HTML reports)
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "server/http/http_types.hpp"

namespace bead::server {

// For documents that run no script: inline styles and data: images only, no framing.
inline constexpr std::string_view kDocumentPolicy =
    "default-src 'none'; style-src 'unsafe-inline'; img-src data:; base-uri 'none'; "
    "form-action 'none'; frame-ancestors 'none'";

// The policy of one of the dashboard's HTML pages: scripts, styles, images and connections
// from the server itself ('self', which covers ws:/wss: to the same host and port), data:
// images (the favicon), and of the inline scripts only the ones in `html` (by their SHA-256:
// the import map, which browsers take inline only); no plugins, no <base>, no framing.
std::string page_policy(std::string_view html);

// The text of each <script> element without a src attribute, with its line breaks normalised
// to "\n" as the browser's parser does before hashing it.
std::vector<std::string> inline_scripts(std::string_view html);

// The CSP source for an inline script: "'sha256-<base64 of its SHA-256>'".
std::string script_hash_source(std::string_view script);

// Sets the headers above on a response about to be written (`tls`: the connection is TLS).
// A Content-Security-Policy already set is kept.
void add_security_headers(http::response_header<>& fields, bool tls);

}  // namespace bead::server
