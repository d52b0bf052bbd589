// Names each request the server answers, so that a client's report ("request id 5f3a…-2c") finds
// the log line with the detail that the answer leaves out (server/http/internal_error.hpp).
#pragma once

#include <string>

namespace bead::server {

// A new id: a random prefix fixed for the process, then a counter, e.g. "5f3a9c1e-00002c".
// Thread-safe.
std::string next_request_id();

}  // namespace bead::server
