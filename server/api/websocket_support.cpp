#include "server/api/websocket_support.hpp"

#include <algorithm>
#include <string>
#include <vector>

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

}  // namespace bead::server
