#include "server/cli/serve_command.hpp"

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <utility>

#include "db/accounts.hpp"
#include "server/api/metrics_route.hpp"
#include "server/auth/token_authenticator.hpp"
#include "server/cli/config_file.hpp"
#include "server/http/http_metrics.hpp"
#include "server/http/log.hpp"
#include "server/json/device_config_json.hpp"

namespace bead::server {

namespace {

// The dashboard installed beside the binary (<prefix>/share/bead/web for <prefix>/bin/bead, as
// the package lays it out), else the source tree's it was built from.
std::string default_web_root() {
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const auto installed = exe.parent_path().parent_path() / "share" / "bead" / "web";
    if (std::filesystem::is_regular_file(installed / "index.html", ec)) return installed.string();
  }
  return BEAD_WEB_ROOT;
}

}  // namespace

ServeOptions::ServeOptions() {
  server.port = 8080;
  // server.web_root stays empty until run_serve: the dashboard beside the binary, unless given.
  server.threads = 4;
  // The telemetry pump above other work (docs/benchmarks.md: at 100 sessions its frames were
  // 106 ms late at the p99 under normal scheduling, 13 ms under SCHED_FIFO 20).
  service.pump.realtime_priority = 20;
}

namespace {

void add_serve_options(CLI::App& app, ServeOptions& o) {
  app.add_option("--bind", o.server.bind, "Address to listen on")->capture_default_str();
  app.add_option("--port", o.server.port, "TCP port (0: any free port)")->capture_default_str();
  app.add_option("--db", o.service.db_path, "SQLite database file")->capture_default_str();
  app.add_option("--web-root", o.server.web_root,
                 "Directory of the dashboard (default: <prefix>/share/bead/web beside "
                 "<prefix>/bin/bead when there is one, else the source tree's web/)");
  app.add_option("--io-threads", o.server.threads, "HTTP/WebSocket threads")
      ->check(CLI::Range(1, 64))
      ->capture_default_str();
  app.add_option("--control-workers", o.service.runner.realtime_workers,
                 "Realtime control threads (0: one per core)")
      ->capture_default_str();
  app.add_option("--control-spin-us", o.service.runner.spin_us,
                 "Realtime workers sleep until this long before each tick, then spin to it "
                 "(0: sleep to the tick; more: punctual ticks for CPU time)")
      ->check(CLI::Range(0, 1000))
      ->capture_default_str();
  app.add_option("--control-cover-at", o.service.runner.cover_at,
                 "A realtime worker ticks a peer's sessions when the peer has not finished a "
                 "period by this fraction of it (1: never)")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  app.add_option("--pump-priority", o.service.pump.realtime_priority,
                 "SCHED_FIFO priority of the telemetry pump, below the control workers' 50 "
                 "(0: normal scheduling)")
      ->check(CLI::Range(0, 49))
      ->capture_default_str();
  app.add_option("--rate", o.control_rate_hz, "Control rate in Hz (default 1000)")
      ->check(CLI::Range(100.0, 2500.0));
  app.add_option("--device", o.device_path,
                 "Device JSON file: virtual mass, caps, arm (docs/api.md \"Device\")");
  CLI::Option* tls_cert =
      app.add_option("--tls-cert", o.server.tls_cert_file,
                     "PEM certificate chain: serve https:// and wss:// only (needs --tls-key)")
          ->check(CLI::ExistingFile);
  CLI::Option* tls_key = app.add_option("--tls-key", o.server.tls_key_file,
                                        "PEM private key of --tls-cert, not encrypted (needs "
                                        "--tls-cert)")
                             ->check(CLI::ExistingFile);
  tls_cert->needs(tls_key);
  tls_key->needs(tls_cert);
  app.add_option("--allowed-origin", o.routes.allowed_origins,
                 "Another origin whose pages may open the WebSocket (repeatable; the server's "
                 "own origin always may)");
  app.add_option("--public-host", o.routes.public_hosts,
                 "A name clients reach this server by (repeatable): the dashboard's WebSocket is "
                 "refused when the Host is none of these, an IP address, localhost or the "
                 "machine's name (DNS rebinding)");
  app.add_option("--token-idle-seconds", o.auth.tokens.idle_s,
                 "A login token expires after this long unused")
      ->check(CLI::Range(10, 7 * 24 * 3600))
      ->capture_default_str();
  app.add_option("--token-lifetime-seconds", o.auth.tokens.absolute_s,
                 "A login token expires this long after the login, however used")
      ->check(CLI::Range(10, 30 * 24 * 3600))
      ->capture_default_str();
  app.add_option("--read-timeout-seconds", o.read_timeout_s,
                 "Time to read a request, write a response, or wait idle on keep-alive")
      ->check(CLI::Range(1, 3600))
      ->capture_default_str();
  app.add_option("--max-websockets-per-user", o.routes.max_websockets_per_user,
                 "Live views one user may have open at once")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  app.add_option("--work-threads", o.work.threads,
                 "Threads for requests that wait on the database, the disk or a report (the io "
                 "threads never do, so the E-STOP never waits for them)")
      ->check(CLI::Range(2, 256))
      ->capture_default_str();
  app.add_option("--work-queue", o.work.queue_limit,
                 "Requests that may wait for a work thread; more are answered 503 busy")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  app.add_option("--max-pdf-reports", o.routes.report_limits.pdf,
                 "PDF reports printed at once (0: none; more: 503 busy)")
      ->check(CLI::Range(0, 64))
      ->capture_default_str();
  app.add_option("--max-html-reports", o.routes.report_limits.html,
                 "HTML reports rendered at once (more: 503 busy)")
      ->check(CLI::Range(1, 64))
      ->capture_default_str();
  app.add_option("--max-exports", o.routes.report_limits.export_,
                 "Exports streamed at once (more: 503 busy)")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  app.add_option("--storage-fault-after-seconds", o.storage_fault_after_s,
                 "Telemetry that cannot be stored for longer stops running sessions safely and "
                 "makes /healthz say degraded")
      ->check(CLI::Range(0.2, 600.0))
      ->capture_default_str();
  app.add_option("--max-connections-per-client", o.server.max_connections_per_client,
                 "Connections one client address may have open at once (HTTP and WebSocket; "
                 "more are closed at once; 0: no limit)")
      ->check(CLI::Range(0, 100000))
      ->capture_default_str();
}

// The database's directory, made its owner's only when made here (like the file, db/connection).
bool make_database_directory(const std::string& db_file) {
  const std::filesystem::path db_path(db_file);
  if (!db_path.has_parent_path()) return true;
  std::error_code ec;
  if (std::filesystem::create_directories(db_path.parent_path(), ec)) {
    std::error_code ignored;  // the file itself is private either way
    std::filesystem::permissions(db_path.parent_path(), std::filesystem::perms::owner_all, ignored);
  }
  if (ec) {
    std::cerr << "bead serve: cannot create the directory " << db_path.parent_path() << ": "
              << ec.message() << "\n";
    return false;
  }
  return true;
}

// On the first start, the admin account with a generated password, shown once.
bool ensure_first_admin(const std::string& db_file) {
  const std::filesystem::path password_file =
      std::filesystem::path(db_file).parent_path() / "initial-admin-password.txt";
  auto accounts = db::AccountStore::open(db_file);
  if (!accounts) {
    std::cerr << "bead serve: cannot open the database " << db_file << ": "
              << accounts.error().message << "\n";
    return false;
  }
  auto initial = accounts->ensure_initial_admin(password_file.string());
  if (!initial) {
    std::cerr << "bead serve: cannot create the first admin account: " << initial.error().message
              << "\n";
    return false;
  }
  if (*initial) {
    // Not a log event: a line for the person starting the server, shown once. The log line
    // after it names the file but never the password, so log collectors do not keep it.
    std::cout << "first start: created user \"admin\" with password " << **initial
              << " (also written to " << password_file.string()
              << ", mode 0600); change it with: bead user passwd --db " << db_file
              << " --username admin --password-stdin" << std::endl;
    log_event(LogLevel::warn, "initial_admin_created",
              {{"user", "admin"}, {"password_file", password_file.string()}});
  }
  return true;
}

}  // namespace

int run_serve(ServeOptions options) {
  // SIGINT/SIGTERM are taken by this thread with sigwait; every thread started below inherits
  // the blocked mask, so none of them is interrupted.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  const std::string& db_file = options.service.db_path;
  if (!make_database_directory(db_file)) return 1;
  ServiceConfig& config = options.service;
  if (auto device = read_device_config(options.device_path, config.session); !device) {
    std::cerr << "bead serve: " << device.error().message << "\n";
    return 2;
  }
  if (options.control_rate_hz) config.session.control_rate_hz = *options.control_rate_hz;
  config.storage_fault_after =
      std::chrono::milliseconds(static_cast<long long>(options.storage_fault_after_s * 1000.0));
  auto services = Services::open(config);
  if (!services) {
    std::cerr << "bead serve: cannot open the database " << db_file << ": "
              << services.error().message << "\n";
    return 1;
  }
  if (int n = (*services)->interrupted_at_start; n > 0)
    log_event(LogLevel::warn, "sessions_interrupted",
              {{"count", std::to_string(n)},
               {"msg", "marked " + std::to_string(n) +
                           " session(s) interrupted (running when the server last stopped)"}});

  // First start: the admin account (before the "listening on" line, which scripts wait for).
  if (!ensure_first_admin(db_file)) return 1;

  AuthConfig& auth_config = options.auth;
  auth_config.db_path = db_file;
  // Password checks run on the work pool: they never take all of it.
  auth_config.verify_slots = std::max(1, options.work.threads - 1);
  auto auth = AuthService::open(auth_config);
  if (!auth) {
    std::cerr << "bead serve: cannot open the accounts in " << db_file << ": "
              << auth.error().message << "\n";
    return 1;
  }

  // Every request's work that may wait (the database, the disk, reports) runs here, never on the
  // io threads (the E-STOP's way); the urgent lane takes only pause/stop/E-STOP requests whose
  // token has to be looked up.
  WorkPool work(options.work);
  WorkPool urgent(WorkPoolConfig{2, 256, "bead-urgent", 0});
  Router router;
  HttpMetrics http_metrics;
  ApiRoutesConfig& routes = options.routes;
  routes.pool = &work;
  routes.auth = auth->get();
  // Over TLS the browser must never send the login cookie over plain HTTP.
  routes.auth_routes.secure_cookie = !options.server.tls_cert_file.empty();
  add_api_routes(router, **services, routes);
  add_metrics_route(router, MetricsSources{(*services)->sessions.get(), &http_metrics});
  TokenAuthenticator authenticator(**auth);
  ServerConfig& server_config = options.server;
  if (server_config.web_root.empty()) server_config.web_root = default_web_root();
  server_config.read_timeout = std::chrono::seconds(options.read_timeout_s);
  server_config.metrics = &http_metrics;
  server_config.pool = &work;
  server_config.urgent_pool = &urgent;
  HttpServer server(server_config, router, authenticator);
  if (auto started = server.start(); !started) {
    std::cerr << "bead serve: " << started.error().message << "\n";
    return 1;
  }
  const std::string url = std::string(server.tls() ? "https://" : "http://") + server_config.bind +
                          ":" + std::to_string(server.port());
  log_event(LogLevel::info, "listening",
            {{"url", url},
             {"db", db_file},
             {"web_root", server_config.web_root},
             {"io_threads", std::to_string(server_config.threads)},
             {"control_workers", std::to_string((*services)->sessions->realtime_workers())},
             {"msg", "listening on " + url}});

  int received = 0;
  sigwait(&signals, &received);
  const auto stopping_at = std::chrono::steady_clock::now();
  const std::string signal_name = received == SIGINT ? "SIGINT" : "SIGTERM";
  log_event(LogLevel::info, "shutdown",
            {{"signal", signal_name}, {"msg", "stopping sessions and flushing telemetry"}});
  const int stopped = (*services)->sessions->shutdown();
  server.stop();
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - stopping_at).count();
  char took[32];
  std::snprintf(took, sizeof took, "%.3f", seconds);
  log_event(LogLevel::info, "stopped",
            {{"sessions_stopped", std::to_string(stopped)},
             {"seconds", took},
             {"msg", "every session stopped and its telemetry committed"}});
  return 0;
}

Command add_serve_command(CLI::App& bead) {
  auto options = std::make_shared<ServeOptions>();
  auto print_config = std::make_shared<bool>(false);
  CLI::App* app = bead.add_subcommand("serve", "Run the HTTP/WebSocket server and the dashboard");
  add_serve_options(*app, *options);
  app->add_flag("--print-config", *print_config,
                "Print a configuration file of every option (those given set, the rest as "
                "commented defaults) and exit")
      ->configurable(false);
  app->fallthrough();  // --config is bead's (server/cli/config_file.hpp)
  return Command{app, [app, options, print_config] {
                   if (!*print_config) return run_serve(*options);
                   std::cout << config_text(*app);
                   return 0;
                 }};
}

}  // namespace bead::server
