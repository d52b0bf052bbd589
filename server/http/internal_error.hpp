// What a client is told of a failure it cannot act on. A 500's error (a database statement that
// failed, a file that could not be written) names tables, SQL and paths: the client gets the
// code "internal_error", a sentence and the request id, and the log gets the detail under that
// id. Other answers, 503s included (busy, shutting_down, degraded: the client can act on those),
// pass unchanged.
#pragma once

#include <string_view>

#include "server/http/http_types.hpp"

namespace bead::server {

// The reply as the client may see it; logs what it hides (event=request_failed).
Reply without_internal_detail(Reply reply, std::string_view request_id, std::string_view method,
                              std::string_view target);

}  // namespace bead::server
