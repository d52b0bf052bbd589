#include "server/cli.hpp"

#include <CLI/CLI.hpp>
#include <array>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>
#include <utility>

#include "db/accounts.hpp"
#include "server/analyze_command.hpp"
#include "server/api_routes.hpp"
#include "server/auth_service.hpp"
#include "server/authenticator.hpp"
#include "server/backup_command.hpp"
#include "server/check_command.hpp"
#include "server/device_config_json.hpp"
#include "server/export_command.hpp"
#include "server/http_metrics.hpp"
#include "server/http_server.hpp"
#include "server/log.hpp"
#include "server/metrics_route.hpp"
#include "server/reanalyze_command.hpp"
#include "server/session_service.hpp"
#include "server/simulate_command.hpp"
#include "server/token_authenticator.hpp"
#include "server/trajectory_command.hpp"
#include "server/user_command.hpp"

namespace bead::server {
namespace {

struct ServeOptions {
  std::string bind = "127.0.0.1";
  std::uint16_t port = 8080;
  std::string db_path = "data/bead.db";
  std::string web_root = BEAD_WEB_ROOT;
  int io_threads = 4;
  unsigned control_workers = 0;
  int control_spin_us = engine::SessionRunnerConfig{}.spin_us;
  double control_cover_at = engine::SessionRunnerConfig{}.cover_at;
  // The telemetry pump above other work (docs/benchmarks.md: at 100 sessions its frames were
  // 106 ms late at the p99 under normal scheduling, 13 ms under SCHED_FIFO 20).
  int pump_priority = 20;
  std::optional<double> control_rate_hz;  // overrides the device file's
  std::string device_path;
  std::string tls_cert_file;  // both or neither: https:// and wss:// instead of http:// and ws://
  std::string tls_key_file;
  std::vector<std::string> allowed_origins;
  std::vector<std::string> public_hosts;
  int token_idle_s = db::TokenPolicy{}.idle_s;
  int token_lifetime_s = db::TokenPolicy{}.absolute_s;
  int read_timeout_s = 30;
  int max_websockets_per_user = ApiRoutesConfig{}.max_websockets_per_user;
  int work_threads = WorkPoolConfig{}.threads;
  std::size_t work_queue = WorkPoolConfig{}.queue_limit;
  ReportLimits report_limits;
  double storage_fault_after_s = 2.0;
  std::size_t max_connections_per_client = ServerConfig{}.max_connections_per_client;
};

int run_serve(const ServeOptions& options) {
  // SIGINT/SIGTERM are taken by this thread with sigwait; every thread started below inherits
  // the blocked mask, so none of them is interrupted.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  const std::filesystem::path db_path(options.db_path);
  if (db_path.has_parent_path()) {
    std::error_code ec;
    // A directory made here for the database is its owner's only, like the file (db/connection).
    if (std::filesystem::create_directories(db_path.parent_path(), ec)) {
      std::error_code ignored;  // the file itself is private either way
      std::filesystem::permissions(db_path.parent_path(), std::filesystem::perms::owner_all,
                                   ignored);
    }
    if (ec) {
      std::cerr << "bead serve: cannot create the directory " << db_path.parent_path() << ": "
                << ec.message() << "\n";
      return 1;
    }
  }
  ServiceConfig config;
  config.db_path = options.db_path;
  if (auto device = read_device_config(options.device_path, config.session); !device) {
    std::cerr << "bead serve: " << device.error().message << "\n";
    return 2;
  }
  if (options.control_rate_hz) config.session.control_rate_hz = *options.control_rate_hz;
  config.runner.realtime_workers = options.control_workers;
  config.runner.spin_us = options.control_spin_us;
  config.runner.cover_at = options.control_cover_at;
  config.pump.realtime_priority = options.pump_priority;
  config.storage_fault_after =
      std::chrono::milliseconds(static_cast<long long>(options.storage_fault_after_s * 1000.0));
  auto service = SessionService::open(config);
  if (!service) {
    std::cerr << "bead serve: cannot open the database " << options.db_path << ": "
              << service.error().message << "\n";
    return 1;
  }
  if (int n = (*service)->interrupted_at_start(); n > 0)
    log_event(LogLevel::warn, "sessions_interrupted",
              {{"count", std::to_string(n)},
               {"msg", "marked " + std::to_string(n) +
                           " session(s) interrupted (running when the server last stopped)"}});

  // First start: the admin account, with a generated password shown once (before the
  // "listening on" line, which scripts wait for).
  const std::filesystem::path password_file = db_path.parent_path() / "initial-admin-password.txt";
  {
    auto accounts = db::AccountStore::open(options.db_path);
    if (!accounts) {
      std::cerr << "bead serve: cannot open the database " << options.db_path << ": "
                << accounts.error().message << "\n";
      return 1;
    }
    auto initial = accounts->ensure_initial_admin(password_file.string());
    if (!initial) {
      std::cerr << "bead serve: cannot create the first admin account: " << initial.error().message
                << "\n";
      return 1;
    }
    if (*initial) {
      // Not a log event: a line for the person starting the server, shown once. The log line
      // after it names the file but never the password, so log collectors do not keep it.
      std::cout << "first start: created user \"admin\" with password " << **initial
                << " (also written to " << password_file.string()
                << ", mode 0600); change it with: bead user passwd --db " << options.db_path
                << " --username admin --password-stdin" << std::endl;
      log_event(LogLevel::warn, "initial_admin_created",
                {{"user", "admin"}, {"password_file", password_file.string()}});
    }
  }

  AuthConfig auth_config;
  auth_config.db_path = options.db_path;
  auth_config.tokens.idle_s = options.token_idle_s;
  auth_config.tokens.absolute_s = options.token_lifetime_s;
  // Password checks run on the work pool: they never take all of it.
  auth_config.verify_slots = std::max(1, options.work_threads - 1);
  auto auth = AuthService::open(auth_config);
  if (!auth) {
    std::cerr << "bead serve: cannot open the accounts in " << options.db_path << ": "
              << auth.error().message << "\n";
    return 1;
  }

  // Every request's work that may wait (the database, the disk, reports) runs here, never on the
  // io threads (the E-STOP's way); the urgent lane takes only pause/stop/E-STOP requests whose
  // token has to be looked up.
  WorkPool work(WorkPoolConfig{options.work_threads, options.work_queue, "bead-work"});
  WorkPool urgent(WorkPoolConfig{2, 256, "bead-urgent", 0});
  Router router;
  HttpMetrics http_metrics;
  ApiRoutesConfig routes;
  routes.report_limits = options.report_limits;
  routes.pool = &work;
  routes.auth = auth->get();
  routes.allowed_origins = options.allowed_origins;
  routes.public_hosts = options.public_hosts;
  routes.max_websockets_per_user = options.max_websockets_per_user;
  // Over TLS the browser must never send the login cookie over plain HTTP.
  routes.auth_routes.secure_cookie = !options.tls_cert_file.empty();
  add_api_routes(router, **service, routes);
  add_metrics_route(router, MetricsSources{service->get(), &http_metrics});
  TokenAuthenticator authenticator(**auth);
  ServerConfig server_config;
  server_config.bind = options.bind;
  server_config.port = options.port;
  server_config.web_root = options.web_root;
  server_config.threads = options.io_threads;
  server_config.tls_cert_file = options.tls_cert_file;
  server_config.tls_key_file = options.tls_key_file;
  server_config.read_timeout = std::chrono::seconds(options.read_timeout_s);
  server_config.max_connections_per_client = options.max_connections_per_client;
  server_config.metrics = &http_metrics;
  server_config.pool = &work;
  server_config.urgent_pool = &urgent;
  HttpServer server(server_config, router, authenticator);
  if (auto started = server.start(); !started) {
    std::cerr << "bead serve: " << started.error().message << "\n";
    return 1;
  }
  const std::string url = std::string(server.tls() ? "https://" : "http://") + options.bind + ":" +
                          std::to_string(server.port());
  log_event(LogLevel::info, "listening",
            {{"url", url},
             {"db", options.db_path},
             {"web_root", options.web_root},
             {"io_threads", std::to_string(options.io_threads)},
             {"control_workers", std::to_string((*service)->realtime_workers())},
             {"msg", "listening on " + url}});

  int received = 0;
  sigwait(&signals, &received);
  const auto stopping_at = std::chrono::steady_clock::now();
  const std::string signal_name = received == SIGINT ? "SIGINT" : "SIGTERM";
  log_event(LogLevel::info, "shutdown",
            {{"signal", signal_name}, {"msg", "stopping sessions and flushing telemetry"}});
  const int stopped = (*service)->shutdown();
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

}  // namespace

int run_cli(int argc, char** argv) {
  CLI::App app{"Bead: robot-mediated arm therapy server and simulator"};
  app.require_subcommand(1);

  ServeOptions serve;
  CLI::App* serve_cmd =
      app.add_subcommand("serve", "Run the HTTP/WebSocket server and the dashboard");
  serve_cmd->add_option("--bind", serve.bind, "Address to listen on")->capture_default_str();
  serve_cmd->add_option("--port", serve.port, "TCP port (0: any free port)")->capture_default_str();
  serve_cmd->add_option("--db", serve.db_path, "SQLite database file")->capture_default_str();
  serve_cmd->add_option("--web-root", serve.web_root, "Directory of the dashboard")
      ->capture_default_str();
  serve_cmd->add_option("--io-threads", serve.io_threads, "HTTP/WebSocket threads")
      ->check(CLI::Range(1, 64))
      ->capture_default_str();
  serve_cmd
      ->add_option("--control-workers", serve.control_workers,
                   "Realtime control threads (0: one per core)")
      ->capture_default_str();
  serve_cmd
      ->add_option("--control-spin-us", serve.control_spin_us,
                   "Realtime workers sleep until this long before each tick, then spin to it "
                   "(0: sleep to the tick; more: punctual ticks for CPU time)")
      ->check(CLI::Range(0, 1000))
      ->capture_default_str();
  serve_cmd
      ->add_option("--control-cover-at", serve.control_cover_at,
                   "A realtime worker ticks a peer's sessions when the peer has not finished a "
                   "period by this fraction of it (1: never)")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  serve_cmd
      ->add_option("--pump-priority", serve.pump_priority,
                   "SCHED_FIFO priority of the telemetry pump, below the control workers' 50 "
                   "(0: normal scheduling)")
      ->check(CLI::Range(0, 49))
      ->capture_default_str();
  serve_cmd->add_option("--rate", serve.control_rate_hz, "Control rate in Hz (default 1000)")
      ->check(CLI::Range(100.0, 2500.0));
  serve_cmd->add_option("--device", serve.device_path,
                        "Device JSON file: virtual mass, caps, arm (docs/api.md \"Device\")");
  CLI::Option* tls_cert =
      serve_cmd
          ->add_option("--tls-cert", serve.tls_cert_file,
                       "PEM certificate chain: serve https:// and wss:// only (needs --tls-key)")
          ->check(CLI::ExistingFile);
  CLI::Option* tls_key =
      serve_cmd
          ->add_option("--tls-key", serve.tls_key_file,
                       "PEM private key of --tls-cert, not encrypted (needs --tls-cert)")
          ->check(CLI::ExistingFile);
  tls_cert->needs(tls_key);
  tls_key->needs(tls_cert);
  serve_cmd->add_option("--allowed-origin", serve.allowed_origins,
                        "Another origin whose pages may open the WebSocket (repeatable; the "
                        "server's own origin always may)");
  serve_cmd->add_option("--public-host", serve.public_hosts,
                        "A name clients reach this server by (repeatable): the dashboard's "
                        "WebSocket is refused when the Host is none of these, an IP address, "
                        "localhost or the machine's name (DNS rebinding)");
  serve_cmd
      ->add_option("--token-idle-seconds", serve.token_idle_s,
                   "A login token expires after this long unused")
      ->check(CLI::Range(10, 7 * 24 * 3600))
      ->capture_default_str();
  serve_cmd
      ->add_option("--token-lifetime-seconds", serve.token_lifetime_s,
                   "A login token expires this long after the login, however used")
      ->check(CLI::Range(10, 30 * 24 * 3600))
      ->capture_default_str();
  serve_cmd
      ->add_option("--read-timeout-seconds", serve.read_timeout_s,
                   "Time to read a request, write a response, or wait idle on keep-alive")
      ->check(CLI::Range(1, 3600))
      ->capture_default_str();
  serve_cmd
      ->add_option("--max-websockets-per-user", serve.max_websockets_per_user,
                   "Live views one user may have open at once")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  serve_cmd
      ->add_option("--work-threads", serve.work_threads,
                   "Threads for requests that wait on the database, the disk or a report (the io "
                   "threads never do, so the E-STOP never waits for them)")
      ->check(CLI::Range(2, 256))
      ->capture_default_str();
  serve_cmd
      ->add_option("--work-queue", serve.work_queue,
                   "Requests that may wait for a work thread; more are answered 503 busy")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  serve_cmd
      ->add_option("--max-pdf-reports", serve.report_limits.pdf,
                   "PDF reports printed at once (0: none; more: 503 busy)")
      ->check(CLI::Range(0, 64))
      ->capture_default_str();
  serve_cmd
      ->add_option("--max-html-reports", serve.report_limits.html,
                   "HTML reports rendered at once (more: 503 busy)")
      ->check(CLI::Range(1, 64))
      ->capture_default_str();
  serve_cmd
      ->add_option("--max-exports", serve.report_limits.export_,
                   "Exports streamed at once (more: 503 busy)")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  serve_cmd
      ->add_option("--storage-fault-after-seconds", serve.storage_fault_after_s,
                   "Telemetry that cannot be stored for longer stops running sessions safely and "
                   "makes /healthz say degraded")
      ->check(CLI::Range(0.2, 600.0))
      ->capture_default_str();
  serve_cmd
      ->add_option("--max-connections-per-client", serve.max_connections_per_client,
                   "Connections one client address may have open at once (HTTP and WebSocket; "
                   "more are closed at once; 0: no limit)")
      ->check(CLI::Range(0, 100000))
      ->capture_default_str();

  SimulateOptions simulate;
  CLI::App* simulate_cmd = app.add_subcommand(
      "simulate", "Run a session plan headless in fast pacing and write the result as JSON");
  simulate_cmd->add_option("--plan", simulate.plan_path, "Plan JSON file ({\"exercises\": [...]})")
      ->required();
  simulate_cmd->add_option("--patient", simulate.patient_path,
                           "Patient model JSON file (default: limp arm, seed 0)");
  simulate_cmd->add_option("--out", simulate.out_path, "Result JSON file ('-' for stdout)")
      ->capture_default_str();
  simulate_cmd->add_option("--rate", simulate.control_rate_hz, "Control rate in Hz (default 1000)")
      ->check(CLI::Range(100.0, 2500.0));
  simulate_cmd->add_option("--device", simulate.device_path,
                           "Device JSON file: virtual mass, caps, arm (docs/api.md \"Device\")");

  TrajectoryOptions trajectory;
  CLI::App* trajectory_cmd = app.add_subcommand(
      "trajectory", "Sample a trajectory spec (docs/api.md) and print it as CSV on stdout");
  trajectory_cmd->add_option("--spec", trajectory.spec_path, "Spec JSON file ('-' for stdin)")
      ->required();
  trajectory_cmd->add_option("--rate", trajectory.rate_hz, "Samples per second")
      ->capture_default_str();

  AnalyzeOptions analyze;
  CLI::App* analyze_cmd = app.add_subcommand(
      "analyze", "Movement metrics of a recorded movement (CSV t,x,y,z) as JSON or CSV");
  analyze_cmd->add_option("--input", analyze.input_path, "CSV file ('-' for stdin)")->required();
  analyze_cmd->add_option("--format", analyze.format, "json or csv")->capture_default_str();

  ReanalyzeOptions reanalyze;
  CLI::App* reanalyze_cmd = app.add_subcommand(
      "reanalyze", "Recompute stored trials' metrics with the current analysis version");
  reanalyze_cmd->add_option("--db", reanalyze.db_path, "SQLite database file")
      ->capture_default_str();
  reanalyze_cmd->add_option("--session", reanalyze.session_id, "Only this session");
  reanalyze_cmd->add_flag("--all", reanalyze.all, "Also trials already at the current version");
  reanalyze_cmd->add_option("--device", reanalyze.device_path,
                            "Device JSON file the server runs with (docs/api.md \"Device\")");

  BackupOptions backup;
  CLI::App* backup_cmd = app.add_subcommand(
      "backup", "Copy the database to a file, safely while bead serve runs on it");
  backup_cmd->add_option("--db", backup.db_path, "SQLite database file (only read)")
      ->capture_default_str();
  backup_cmd->add_option("--out", backup.out_path, "Backup file to write")->required();
  backup_cmd->add_flag("--force", backup.force, "Replace --out if it exists");

  CheckOptions check;
  CLI::App* check_cmd =
      app.add_subcommand("check", "Check the database's integrity and foreign keys (read-only)");
  check_cmd->add_option("--db", check.db_path, "SQLite database file (only read)")
      ->capture_default_str();

  ExportOptions export_options;
  CLI::App* export_cmd = app.add_subcommand(
      "export", "Write a stored session as JSON (everything) or CSV (one table), as the API does");
  export_cmd->add_option("--db", export_options.db_path, "SQLite database file")
      ->capture_default_str();
  export_cmd->add_option("--session", export_options.session_id, "Session id")->required();
  export_cmd->add_option("--format", export_options.format, "json or csv")->capture_default_str();
  export_cmd->add_option("--table", export_options.table, "CSV: telemetry, trials or events");
  export_cmd->add_option("--out", export_options.out_path, "Output file ('-': stdout)")
      ->capture_default_str();

  UserOptions user;
  CLI::App* user_cmd =
      app.add_subcommand("user", "Manage the accounts of a database (add, passwd, list, disable)");
  user_cmd->require_subcommand(1);
  CLI::App* user_add = user_cmd->add_subcommand("add", "Create a user; the password from stdin");
  CLI::App* user_passwd = user_cmd->add_subcommand(
      "passwd", "Set a user's password from stdin (logs the user out everywhere)");
  CLI::App* user_list = user_cmd->add_subcommand("list", "Print every user, one JSON line each");
  CLI::App* user_disable = user_cmd->add_subcommand(
      "disable", "Disable a user (no more logins; logs the user out everywhere)");
  for (CLI::App* sub : {user_add, user_passwd, user_list, user_disable}) {
    sub->add_option("--db", user.db_path, "SQLite database file (must exist)")
        ->capture_default_str();
  }
  for (CLI::App* sub : {user_add, user_passwd, user_disable}) {
    sub->add_option("--username", user.username, "User name: 1-64 of a-z 0-9 . _ -")->required();
  }
  user_add->add_option("--role", user.role, "admin or therapist")
      ->required()
      ->check(CLI::IsMember({"admin", "therapist"}));
  for (CLI::App* sub : {user_add, user_passwd}) {
    sub->add_flag("--password-stdin", user.password_stdin,
                  "Read the password (12-1024 bytes) from the first line of stdin");
  }

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help is a success; every usage error exits 2, as bad input does after parsing.
    return app.exit(e) == 0 ? 0 : 2;
  }
  if (serve_cmd->parsed()) return run_serve(serve);
  if (simulate_cmd->parsed()) return run_simulate(simulate);
  if (trajectory_cmd->parsed()) return run_trajectory(trajectory);
  if (analyze_cmd->parsed()) return run_analyze(analyze);
  if (reanalyze_cmd->parsed()) return run_reanalyze(reanalyze);
  if (backup_cmd->parsed()) return run_backup(backup);
  if (check_cmd->parsed()) return run_check(check);
  if (export_cmd->parsed()) return run_export(export_options);
  if (user_cmd->parsed()) {
    const std::array<std::pair<CLI::App*, UserAction>, 4> actions = {{
        {user_add, UserAction::add},
        {user_passwd, UserAction::passwd},
        {user_list, UserAction::list},
        {user_disable, UserAction::disable},
    }};
    for (const auto& [sub, action] : actions) {
      if (sub->parsed()) return run_user(action, user);
    }
  }
  return 2;
}

}  // namespace bead::server
