#include "server/api/websocket_support.hpp"

#include <algorithm>
#include <string>
#include <vector>

#include "server/api/route_helpers.hpp"
#include "server/http/error_reply.hpp"
#include "server/http/own_host.hpp"

namespace bead::server {

bool run_blocking(WorkPool* pool, std::function<void()> work) {
  if (pool == nullptr) {
    work();
    return true;
  }
  return pool->try_post(std::move(work));
}

bool origin_allowed(const Request& request, const ApiRoutesConfig& config) {
  const auto origin = request.find(http::field::origin);
  if (origin == request.end()) return true;
  const std::string_view value = origin->value();
  const auto& allowed = config.allowed_origins;
  if (std::find(allowed.begin(), allowed.end(), value) != allowed.end()) return true;
  const auto host = request.find(http::field::host);
  if (host == request.end()) return false;
  // The server's own origin, as long as the Host is a name of this server's.
  std::vector<std::string> names = config.public_hosts;
  for (const auto& o : allowed) names.push_back(origin_host(o));
  if (!host_is_ours(host->value(), names)) return false;
  const std::string own(host->value());
  return value == "http://" + own || value == "https://" + own;
}

void audit_socket(const RequestContext& c, const ApiRoutesConfig& config, std::string_view action,
                  int status) {
  if (config.auth != nullptr)
    config.auth->audit(c.principal, std::string(action), std::string(c.request.target()),
                       c.remote_address, status);
}

std::optional<Response> refuse_session_socket(const RequestContext& c, LiveSocket socket,
                                              SessionService& service,
                                              const ApiRoutesConfig& config,
                                              std::string_view action) {
  const auto refuse = [&](Response res) {
    audit_socket(c, config, action, static_cast<int>(res.result_int()));
    return res;
  };
  if (!origin_allowed(c.request, config)) {
    return refuse(error_response(http::status::forbidden, engine::ErrorCode::forbidden,
                                 "WebSocket connections from this Origin are not allowed (see "
                                 "bead serve --allowed-origin)",
                                 "Origin"));
  }
  auto id = id_param(c);
  if (!id) return refuse(error_reply(id.error()));
  // The patient screen's socket takes a display of its session; the therapist's never does.
  DisplayRegistry* displays =
      socket == LiveSocket::patient && config.auth != nullptr ? &config.auth->displays() : nullptr;
  if (auto allowed = check_live_socket(socket, service, displays, *c.principal, *id); !allowed)
    return refuse(error_reply(allowed.error()));
  return std::nullopt;
}

}  // namespace bead::server
