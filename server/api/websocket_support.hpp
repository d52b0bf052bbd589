// What the session WebSockets (the therapist's and the patient screen's) share.
#pragma once

#include <functional>
#include <optional>
#include <string_view>

#include "server/api/access_policy.hpp"
#include "server/api/api_routes.hpp"
#include "server/api/session_service.hpp"
#include "server/http/http_types.hpp"
#include "server/http/work_pool.hpp"

namespace bead::server {

// Runs `work` on the pool when there is one, else here; false when the pool is full.
bool run_blocking(WorkPool* pool, std::function<void()> work);

// A browser's upgrade comes from the server's own origin or an allowed one (no Origin: not a
// browser, which still needs a token).
bool origin_allowed(const Request& request, const ApiRoutesConfig& config);

// An upgrade of a session's socket, in the audit log as `action` with the status answered.
void audit_socket(const RequestContext& c, const ApiRoutesConfig& config, std::string_view action,
                  int status);

// What both session sockets check before an upgrade: the Origin, the {id}, and who may open
// `socket` of that session (check_live_socket). The refusal, audited; nullopt: go on.
std::optional<Response> refuse_session_socket(const RequestContext& c, LiveSocket socket,
                                              SessionService& service,
                                              const ApiRoutesConfig& config,
                                              std::string_view action);

}  // namespace bead::server
