// The E-STOP under faults (docs/benchmarks.md "The E-STOP under faults"): the real `bead serve`
// with N realtime sessions running (1 kHz, recorded at full rate), and for each scenario a fresh
// server in which K of them are e-stopped one after another, alternately over HTTP
// (POST /api/sessions/{id}/estop on a keep-alive connection) and over each session's WebSocket
// ({"command": "estop"}), while the fault runs:
//   idle            nothing else
//   db_locked       another process holds the database's write lock (sqlite3: BEGIN IMMEDIATE)
//                   and 6 API writes wait for it
//   disk_full       the database's file system is full (a tmpfs, filled; needs root)
//   report_flood    8 clients pull the HTML report of a long session over and over
//   export_flood    8 clients pull its telemetry CSV over and over
//   login_flood     8 clients log in over and over (real Argon2id checks)
//   slow_sockets    200 connections that send a request header one byte a second
// The figure is the client's round trip: from just before the request is written to the answer,
// which the server sends once the robot's tick has honoured the E-STOP (the first tick without
// a commanded force), so it bounds the time from the client's send to the robot's safe state.
// Beside it, the server's own bead_estop_latency_seconds (the request's arrival to that tick).
//
// The load generators share the machine with the server, which on a network they would not: they
// run at nice 10, and the threads that send the E-STOPs and read their answers at nice -10 where
// permitted (root), so that the figure is the server's handling of the fault, not the server or
// the measuring client waiting for the load generators' own CPU time.
//
// Run: build/tests/bench/estop_fault_bench [--sessions 150] [--estops 40] [--warmup 2]
//      [--only SCENARIO,...] [--bead build/bead]
// Prints a table; exits non-zero only when it could not run.
#include <sys/mount.h>
#include <sys/resource.h>
#include <sys/syscall.h>

#include <condition_variable>
#include <functional>

#include "tests/bench/live_server.hpp"

using namespace bead::bench;

namespace {

struct Options {
  int sessions = 150;
  int estops = 40;
  double warmup = 2;
  std::vector<std::string> only;
  std::string bead = default_bead_binary();
};

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) fail(a + " needs a value");
      return argv[++i];
    };
    if (a == "--sessions") {
      o.sessions = std::stoi(value());
    } else if (a == "--estops") {
      o.estops = std::stoi(value());
    } else if (a == "--warmup") {
      o.warmup = std::stod(value());
    } else if (a == "--only") {
      std::stringstream list(value());
      std::string name;
      while (std::getline(list, name, ',')) o.only.push_back(name);
    } else if (a == "--bead") {
      o.bead = value();
    } else {
      fail("unknown option " + a);
    }
  }
  if (o.estops < 2 || o.estops > o.sessions) fail("--estops must be 2..--sessions");
  return o;
}

// This thread ahead of the load generators (nice -10); false when not permitted.
bool measure_first() {
  return setpriority(PRIO_PROCESS, static_cast<id_t>(syscall(SYS_gettid)), -10) == 0;
}

// A session's WebSocket, read on one thread: the time of each command_result.
class CommandSocket {
 public:
  CommandSocket(unsigned short port, const std::string& token, std::int64_t id) : ws_(ioc_) {
    auto& lowest = beast::get_lowest_layer(ws_);
    lowest.connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), port));
    lowest.socket().set_option(tcp::no_delay(true));
    ws_.set_option(websocket::stream_base::decorator([token](websocket::request_type& req) {
      req.set(http::field::authorization, "Bearer " + token);
    }));
    ws_.handshake("127.0.0.1", "/ws/sessions/" + std::to_string(id));
    reader_ = std::thread([this] {
      measure_first();
      try {
        for (;;) {
          beast::flat_buffer buffer;
          ws_.read(buffer);
          const auto text = beast::buffers_to_string(buffer.data());
          if (text.find("\"command_result\"") == std::string::npos) continue;
          std::lock_guard lock(mutex_);
          answered_ns_ = now_ns();
          answer_ = text;
          cv_.notify_all();
        }
      } catch (const std::exception&) {
        std::lock_guard lock(mutex_);
        closed_ = true;
        cv_.notify_all();
      }
    });
  }
  ~CommandSocket() {
    beast::error_code ec;
    beast::get_lowest_layer(ws_).socket().shutdown(tcp::socket::shutdown_both, ec);
    beast::get_lowest_layer(ws_).socket().close(ec);
    if (reader_.joinable()) reader_.join();
  }

  // The round trip of an e-stop in seconds.
  double estop() {
    const std::string message = R"({"command": "estop"})";
    std::unique_lock lock(mutex_);
    answered_ns_ = 0;
    const auto sent = now_ns();
    lock.unlock();
    ws_.text(true);
    ws_.write(net::buffer(message));
    lock.lock();
    if (!cv_.wait_for(lock, std::chrono::seconds(30), [&] { return answered_ns_ != 0 || closed_; }))
      fail("no command_result within 30 s");
    if (closed_) fail("the WebSocket closed before its command_result");
    if (answer_.find("\"ok\":true") == std::string::npos) fail("e-stop over WebSocket: " + answer_);
    return static_cast<double>(answered_ns_ - sent) * 1e-9;
  }

 private:
  net::io_context ioc_;
  websocket::stream<beast::tcp_stream> ws_;
  std::thread reader_;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::int64_t answered_ns_ = 0;
  std::string answer_;
  bool closed_ = false;
};

// Threads doing `work` over and over until stopped, at nice 10.
class Load {
 public:
  Load(int threads, std::function<void(std::atomic<bool>&)> work) {
    for (int i = 0; i < threads; ++i)
      threads_.emplace_back([this, work] {
        (void)setpriority(PRIO_PROCESS, static_cast<id_t>(syscall(SYS_gettid)), 10);
        work(stop_);
      });
  }
  ~Load() {
    stop_ = true;
    for (auto& t : threads_) t.join();
  }

 private:
  std::atomic<bool> stop_{false};
  std::vector<std::thread> threads_;
};

// 200 connections sending a request header one byte a second (the server's read timeout ends
// them; each is opened again).
class SlowSockets {
 public:
  SlowSockets(unsigned short port, int n) : work_(net::make_work_guard(ioc_)) {
    for (int i = 0; i < n; ++i) sockets_.push_back(std::make_unique<tcp::socket>(ioc_));
    thread_ = std::thread([this, port] {
      (void)setpriority(PRIO_PROCESS, static_cast<id_t>(syscall(SYS_gettid)), 10);
      const std::string header = "GET /api/patients HTTP/1.1\r\nHost: 127.0.0.1\r\nX-Slow: ";
      std::size_t sent = 0;
      while (!stop_) {
        for (auto& s : sockets_) {
          beast::error_code ec;
          if (!s->is_open()) {
            s->connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), port), ec);
            if (ec) continue;
          }
          net::write(*s, net::buffer(&header[sent % header.size()], 1), ec);
          if (ec) s->close(ec);
        }
        ++sent;
        for (int i = 0; i < 10 && !stop_; ++i)
          std::this_thread::sleep_for(std::chrono::milliseconds(100));
      }
    });
  }
  ~SlowSockets() {
    stop_ = true;
    thread_.join();
  }

 private:
  net::io_context ioc_;
  net::executor_work_guard<net::io_context::executor_type> work_;
  std::vector<std::unique_ptr<tcp::socket>> sockets_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

// sqlite3 in another process holding the database's write lock until it is killed; returns
// once it holds it.
pid_t lock_database(const std::string& db_path) {
  int in[2];
  int out[2];
  if (pipe(in) != 0 || pipe(out) != 0) fail("pipe failed");
  const pid_t pid = fork();
  if (pid < 0) fail("fork failed");
  if (pid == 0) {
    setpgid(0, 0);  // its own group: the kill takes the sleep it runs too
    dup2(in[0], STDIN_FILENO);
    dup2(out[1], STDOUT_FILENO);
    close(in[1]);
    close(out[0]);
    execlp("sqlite3", "sqlite3", db_path.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  close(in[0]);
  close(out[1]);
  const std::string commands =
      "PRAGMA busy_timeout = 10000;\nBEGIN IMMEDIATE;\n.print locked\n.shell sleep 600\n";
  if (write(in[1], commands.data(), commands.size()) != static_cast<ssize_t>(commands.size()))
    fail("cannot talk to sqlite3");
  std::string said;  // the PRAGMA's answer, then "locked"
  char buffer[256];
  while (said.find("locked") == std::string::npos) {
    const auto n = read(out[0], buffer, sizeof buffer);
    if (n <= 0) fail("sqlite3 did not take the lock: " + said);
    said.append(buffer, static_cast<std::size_t>(n));
  }
  close(out[0]);
  return pid;  // in[1] stays open: sqlite3 waits in its sleep
}

struct Row {
  std::string scenario;
  std::string note;
  std::vector<double> http, ws;
  double server_p50 = 0, server_p99 = 0, server_max = 0;
  double misses = 0, ticks = 0;
};

// A file system of `size` at `dir` for the disk_full scenario; false when it cannot be mounted.
bool mount_small(const std::string& dir, const std::string& size) {
  return mount("tmpfs", dir.c_str(), "tmpfs", 0, ("size=" + size).c_str()) == 0;
}

void fill(const std::string& dir) {
  std::ofstream out(dir + "/filler", std::ios::binary);
  const std::string chunk(1 << 16, 'x');
  while (out.write(chunk.data(), static_cast<std::streamsize>(chunk.size()))) {
  }
}

// The e-stops, alternately over HTTP and the WebSocket; sorted round trips into `row`.
void measure(const Options& o, const std::vector<std::int64_t>& ids,
             std::vector<std::unique_ptr<CommandSocket>>& sockets, HttpClient& http,
             const std::string& token, Row& row) {
  for (int k = 0; k < o.estops; ++k) {
    const auto id = ids[static_cast<std::size_t>(k)];
    if (k % 2 == 1) {
      row.ws.push_back(sockets[static_cast<std::size_t>(k)]->estop());
      continue;
    }
    const auto t = Clock::now();
    const auto answer =
        http.request(http::verb::post, "/api/sessions/" + std::to_string(id) + "/estop", "", token);
    row.http.push_back(std::chrono::duration<double>(Clock::now() - t).count());
    if (answer.status != 200 || answer.body.find("\"aborted\"") == std::string::npos)
      fail("e-stop over HTTP: HTTP " + std::to_string(answer.status) + " " +
           answer.body.substr(0, 200));
  }
  std::sort(row.http.begin(), row.http.end());
  std::sort(row.ws.begin(), row.ws.end());
}

Row run(const Options& o, const std::string& scenario) {
  Row row;
  row.scenario = scenario;
  std::string dir;
  if (scenario == "disk_full") {
    char dir_template[] = "/tmp/bead-estop-disk-XXXXXX";
    if (!mkdtemp(dir_template)) fail("mkdtemp failed");
    dir = dir_template;
    if (!mount_small(dir, "256m")) {
      std::filesystem::remove(dir);
      row.note = "skipped: cannot mount a tmpfs (needs root)";
      return row;
    }
  }
  struct Unmount {
    std::string dir;
    ~Unmount() {
      if (dir.empty()) return;
      umount2(dir.c_str(), MNT_DETACH);
      std::error_code ec;
      std::filesystem::remove(dir, ec);
    }
  } unmount{dir};

  // The storage watchdog would stop every session a few seconds into a storage fault: here the
  // E-STOP is measured while the fault lasts.
  ServerProcess server(o.bead, {"--storage-fault-after-seconds", "600"}, dir);
  HttpClient http(server.port());
  const std::string token = login(http, server.admin_password());
  const auto patient =
      http.json(http::verb::post, "/api/patients", 201, {{"display_name", "ESTOP"}}, token);
  std::int64_t report_session = 0;
  if (scenario == "report_flood" || scenario == "export_flood") {
    nlohmann::json plan = long_plan();
    plan["exercises"][0]["repetitions"] = 10;
    const auto s = http.json(http::verb::post, "/api/sessions", 201,
                             {{"patient_id", patient["id"]},
                              {"plan", plan},
                              {"patient_model", {{"strength", 0}, {"seed", 1}}},
                              {"pacing", "fast"}},
                             token);
    report_session = s["id"];
    http.json(http::verb::post, "/api/sessions/" + std::to_string(report_session) + "/start", 200,
              nullptr, token);
    for (int i = 0; i < 600; ++i) {
      const auto got = http.json(http::verb::get, "/api/sessions/" + std::to_string(report_session),
                                 200, nullptr, token);
      if (got["state"] == "completed") break;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  }
  std::vector<std::int64_t> ids;
  for (int i = 0; i < o.sessions; ++i) {
    const auto s = http.json(http::verb::post, "/api/sessions", 201,
                             {{"patient_id", patient["id"]},
                              {"plan", long_plan()},
                              {"patient_model", {{"strength", 0}, {"seed", i}}},
                              {"pacing", "realtime"}},
                             token);
    ids.push_back(s["id"]);
  }
  for (const auto id : ids)
    http.json(http::verb::post, "/api/sessions/" + std::to_string(id) + "/start", 200, nullptr,
              token);
  // Every second target is e-stopped over its WebSocket, opened before the fault.
  std::vector<std::unique_ptr<CommandSocket>> sockets(static_cast<std::size_t>(o.estops));
  for (int k = 1; k < o.estops; k += 2)
    sockets[static_cast<std::size_t>(k)] =
        std::make_unique<CommandSocket>(server.port(), token, ids[static_cast<std::size_t>(k)]);
  std::this_thread::sleep_for(std::chrono::duration<double>(o.warmup));
  const auto before = scrape(http);

  std::optional<Load> load;
  std::optional<SlowSockets> slow;
  pid_t locker = -1;
  const unsigned short port = server.port();
  if (scenario == "db_locked") {
    locker = lock_database(server.db_path());
    load.emplace(6, [port, token](std::atomic<bool>& stop) {
      HttpClient writer(port);
      int i = 0;
      while (!stop) {
        try {
          writer.request(http::verb::post, "/api/patients",
                         nlohmann::json{{"display_name", "W" + std::to_string(i++)}}.dump(), token);
        } catch (const std::exception&) {
          std::this_thread::sleep_for(std::chrono::milliseconds(100));
        }
      }
    });
  } else if (scenario == "disk_full") {
    fill(dir);
  } else if (scenario == "report_flood" || scenario == "export_flood") {
    const std::string target =
        "/api/sessions/" + std::to_string(report_session) +
        (scenario == "report_flood" ? "/report?format=html" : "/telemetry?format=csv");
    load.emplace(8, [port, token, target](std::atomic<bool>& stop) {
      HttpClient client(port);
      while (!stop) {
        try {
          if (client.request(http::verb::get, target, "", token).status == 503)
            std::this_thread::sleep_for(std::chrono::milliseconds(5));
        } catch (const std::exception&) {
          std::this_thread::sleep_for(std::chrono::milliseconds(100));
        }
      }
    });
  } else if (scenario == "login_flood") {
    const std::string body =
        nlohmann::json{{"username", "admin"}, {"password", server.admin_password()}}.dump();
    load.emplace(8, [port, body](std::atomic<bool>& stop) {
      HttpClient client(port);
      while (!stop) {
        try {
          if (client.request(http::verb::post, "/api/auth/login", body).status == 429)
            std::this_thread::sleep_for(std::chrono::milliseconds(5));
        } catch (const std::exception&) {
          std::this_thread::sleep_for(std::chrono::milliseconds(100));
        }
      }
    });
  } else if (scenario == "slow_sockets") {
    slow.emplace(port, 200);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(500));  // the fault in full swing
  std::exception_ptr failed;
  std::thread measuring([&] {
    if (!measure_first()) row.note = "(measured at nice 0)";
    try {
      measure(o, ids, sockets, http, token, row);
    } catch (...) {
      failed = std::current_exception();
    }
  });
  measuring.join();
  if (failed) std::rethrow_exception(failed);

  load.reset();
  slow.reset();
  if (locker > 0) {
    kill(-locker, SIGKILL);  // the lock goes with the process
    waitpid(locker, nullptr, 0);
  }
  if (scenario == "disk_full") std::filesystem::remove(dir + "/filler");
  for (int i = 0; i < 200; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    if (scrape(http).sum("bead_estop_latency_seconds_count") >= o.estops) break;
  }
  const auto after = scrape(http);
  row.server_p50 = after.sum("bead_estop_latency_seconds", {"quantile=\"0.5\""});
  row.server_p99 = after.sum("bead_estop_latency_seconds", {"quantile=\"0.99\""});
  row.server_max = after.sum("bead_estop_latency_seconds", {"quantile=\"1\""});
  const std::vector<std::string> rt = {"pacing=\"realtime\""};
  row.ticks = after.sum("bead_ticks_total", rt) - before.sum("bead_ticks_total", rt);
  row.misses = after.sum("bead_deadline_misses_total") - before.sum("bead_deadline_misses_total");
  return row;
}

std::string ms(double seconds) {
  char b[32];
  std::snprintf(b, sizeof b, "%.2f", seconds * 1e3);
  return b;
}

}  // namespace

int run_bench(int argc, char** argv) {
  const Options o = parse(argc, argv);
  if (!std::filesystem::exists(o.bead)) fail("no bead binary at " + o.bead + " (--bead PATH)");
  std::printf("%s\n", machine_line().c_str());
  std::printf("# estop_fault_bench --sessions %d --estops %d --warmup %g\n", o.sessions, o.estops,
              o.warmup);
  std::printf(
      "| scenario | HTTP round trip p50 / p99 / max (ms) | WebSocket round trip p50 / p99 / max "
      "(ms) | both p99 (ms) | server arrival→tick p50 / p99 / max (ms) | deadline misses | "
      "p99 / idle p99 |\n|---|---|---|---|---|---|---|\n");
  std::fflush(stdout);
  double idle_p99 = 0;
  for (const std::string scenario : {"idle", "db_locked", "disk_full", "report_flood",
                                     "export_flood", "login_flood", "slow_sockets"}) {
    if (!o.only.empty() && std::find(o.only.begin(), o.only.end(), scenario) == o.only.end())
      continue;
    const Row r = run(o, scenario);
    if (r.http.empty()) {
      std::printf("| %s | %s | | | | | |\n", scenario.c_str(), r.note.c_str());
      continue;
    }
    std::vector<double> both = r.http;
    both.insert(both.end(), r.ws.begin(), r.ws.end());
    std::sort(both.begin(), both.end());
    const double p99 = percentile(both, 0.99);
    if (scenario == "idle") idle_p99 = p99;
    char misses[64];
    std::snprintf(misses, sizeof misses, "%.0f (%.4f%%)", r.misses,
                  100.0 * r.misses / std::max(1.0, r.ticks));
    std::printf("| %s%s | %s / %s / %s | %s / %s / %s | %s | %s / %s / %s | %s | %s |\n",
                scenario.c_str(), r.note.empty() ? "" : (" " + r.note).c_str(),
                ms(percentile(r.http, 0.5)).c_str(), ms(percentile(r.http, 0.99)).c_str(),
                ms(r.http.back()).c_str(), ms(percentile(r.ws, 0.5)).c_str(),
                ms(percentile(r.ws, 0.99)).c_str(), ms(r.ws.back()).c_str(), ms(p99).c_str(),
                ms(r.server_p50).c_str(), ms(r.server_p99).c_str(), ms(r.server_max).c_str(),
                misses, idle_p99 > 0 ? (std::to_string(p99 / idle_p99).substr(0, 4)).c_str() : "-");
    std::fflush(stdout);
  }
  return 0;
}

int main(int argc, char** argv) {
  try {
    return run_bench(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: could not run: %s\n", argv[0], e.what());
    return 1;
  }
}
