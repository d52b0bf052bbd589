// GET /metrics: the server's figures in the Prometheus text format (docs/api.md "Metrics").
// Outside /api, so like /healthz it needs no token: bind the server to a trusted address or
// filter the path in front of it (it names no patient or user, only counts and session ids).
#pragma once

#include <string>

#include "server/api/service_metrics.hpp"
#include "server/http/http_metrics.hpp"
#include "server/http/router.hpp"

namespace bead::server {

class SessionService;

struct MetricsSources {
  SessionService* service = nullptr;
  const HttpMetrics* http = nullptr;  // null: no bead_http_requests_total
};

// The whole exposition for one scrape.
std::string render_metrics(const ServiceMetrics& service, const HttpMetrics* http);

void add_metrics_route(Router& router, MetricsSources sources);

}  // namespace bead::server
