#pragma once

#include <optional>
#include <string>

#include "server/api/api_routes.hpp"
#include "server/api/services.hpp"
#include "server/auth/auth_service.hpp"
#include "server/cli/command.hpp"
#include "server/http/http_server.hpp"

namespace bead::server {

// What `bead serve` runs with: the configuration of each part, the options bound to its fields.
struct ServeOptions {
  ServiceConfig service;  // the database, the control workers, the pump, storage faults
  AuthConfig auth;        // its db_path is the service's
  ServerConfig server;    // address, port, web root, io threads, TLS, connection limits
  ApiRoutesConfig routes;
  WorkPoolConfig work;
  std::string device_path;                // empty: the default device
  std::optional<double> control_rate_hz;  // overrides the device file's
  int read_timeout_s = 30;
  double storage_fault_after_s = 2.0;

  ServeOptions();
};

// `bead serve`: the HTTP/WebSocket server, the dashboard and the sessions, until SIGINT or
// SIGTERM (then every session is stopped and its telemetry committed, exit status 0).
int run_serve(ServeOptions options);

Command add_serve_command(CLI::App& bead);

}  // namespace bead::server
