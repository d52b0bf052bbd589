// What the session WebSockets (the therapist's and the patient screen's) share.
#pragma once

#include <functional>

#include "server/api/api_routes.hpp"
#include "server/http/http_types.hpp"
#include "server/http/work_pool.hpp"

namespace bead::server {

// Runs `work` on the pool when there is one, else here; false when the pool is full.
bool run_blocking(WorkPool* pool, std::function<void()> work);

// A browser's upgrade comes from the server's own origin or an allowed one (no Origin: not a
// browser, which still needs a token).
bool origin_allowed(const Request& request, const ApiRoutesConfig& config);

}  // namespace bead::server
