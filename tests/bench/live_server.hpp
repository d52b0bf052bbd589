// What the live-server benches (scale_bench, fanout_bench) share: the real `bead serve` as a
// child process on a loopback port with a fresh database, a keep-alive HTTP client, WebSocket
// subscribers that timestamp every telemetry frame, and a reader of GET /metrics.
// Header-only; the benches are single files (tests/bench/CMakeLists.txt).
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <boost/asio/connect.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <regex>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace bead::bench {

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;
using Clock = std::chrono::steady_clock;

// Throws: the bench's main catches it, so that the server child is stopped on the way out.
[[noreturn]] inline void fail(const std::string& what) {
  throw std::runtime_error(what);
}

inline std::int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch())
      .count();
}

// The bead binary beside this bench's build tree (build/tests/bench/X -> build/bead).
inline std::string default_bead_binary() {
  std::error_code ec;
  const auto self = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) return "bead";
  return (self.parent_path().parent_path().parent_path() / "bead").string();
}

inline std::string first_line_of(const char* command) {
  std::string out;
  if (FILE* p = popen(command, "r")) {
    char buffer[256];
    if (std::fgets(buffer, sizeof buffer, p)) out = buffer;
    pclose(p);
  }
  while (!out.empty() && (out.back() == '\n' || out.back() == ' ')) out.pop_back();
  return out;
}

inline std::string machine_line() {
  return "# " + first_line_of("date -u +%FT%TZ") + ", " +
         std::to_string(std::thread::hardware_concurrency()) + " cores," +
         first_line_of("grep -m1 'model name' /proc/cpuinfo | cut -d: -f2") + ", load average " +
         first_line_of("cut -d' ' -f1-3 /proc/loadavg");
}

inline std::string load_average() {
  return first_line_of("cut -d' ' -f1-3 /proc/loadavg");
}

// CPU seconds (user + system) of a process, from /proc/PID/stat.
inline double process_cpu_s(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto close = text.rfind(')');
  if (close == std::string::npos) return 0.0;
  std::istringstream fields(text.substr(close + 2));
  std::string f;
  unsigned long utime = 0, stime = 0;
  for (int i = 3; i <= 15 && fields >> f; ++i) {
    if (i == 14) utime = std::stoul(f);
    if (i == 15) stime = std::stoul(f);
  }
  return static_cast<double>(utime + stime) / static_cast<double>(sysconf(_SC_CLK_TCK));
}

inline double own_cpu_s() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

// `bead serve` on 127.0.0.1, an ephemeral port, a database in a fresh temporary directory (or
// in `dir`, which it then leaves in place but empties).
class ServerProcess {
 public:
  ServerProcess(const std::string& binary, const std::vector<std::string>& extra_args,
                const std::string& dir = "")
      : own_dir_(dir.empty()) {
    char dir_template[] = "/tmp/bead-bench-XXXXXX";
    if (dir.empty() && !mkdtemp(dir_template)) fail("mkdtemp failed");
    dir_ = dir.empty() ? std::string(dir_template) : dir;
    int out[2];
    if (pipe(out) != 0) fail("pipe failed");
    // Every subscriber is the admin, from 127.0.0.1: lift the per-user cap on live views (16)
    // and the per-client cap on connections (64).
    std::vector<std::string> args = {binary,
                                     "serve",
                                     "--bind",
                                     "127.0.0.1",
                                     "--port",
                                     "0",
                                     "--db",
                                     dir_ + "/bead.db",
                                     "--max-websockets-per-user",
                                     "1000",
                                     "--max-connections-per-client",
                                     "0"};
    args.insert(args.end(), extra_args.begin(), extra_args.end());
    pid_ = fork();
    if (pid_ < 0) fail("fork failed");
    if (pid_ == 0) {
      dup2(out[1], STDOUT_FILENO);
      const int devnull = ::open("/dev/null", O_WRONLY);
      if (devnull >= 0) dup2(devnull, STDERR_FILENO);
      close(out[0]);
      std::vector<char*> argv;
      for (auto& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      execv(argv[0], argv.data());
      _exit(127);
    }
    close(out[1]);
    stdout_ = fdopen(out[0], "r");
    const std::regex listening("listening on http://127\\.0\\.0\\.1:(\\d+)");
    const std::regex password("first start: created user \"admin\" with password (\\S+)");
    char line[4096];
    while (std::fgets(line, sizeof line, stdout_)) {
      std::cmatch m;
      if (std::regex_search(line, m, password)) password_ = m[1];
      if (std::regex_search(line, m, listening)) {
        port_ = static_cast<unsigned short>(std::stoi(m[1]));
        break;
      }
    }
    if (port_ == 0) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
      fail("bead serve (" + binary + ") did not start listening");
    }
    // Keep reading its log so that the pipe never fills; BEAD_BENCH_LOG=FILE keeps all of it.
    reader_ = std::thread([this] {
      char buffer[4096];
      const char* keep = std::getenv("BEAD_BENCH_LOG");
      std::FILE* kept = keep != nullptr ? std::fopen(keep, "a") : nullptr;
      while (std::fgets(buffer, sizeof buffer, stdout_)) {
        log_tail_ = buffer;
        if (kept != nullptr) std::fputs(buffer, kept);
      }
      if (kept != nullptr) std::fclose(kept);
    });
  }

  ~ServerProcess() {
    stop();
    std::error_code ec;
    if (own_dir_) {
      std::filesystem::remove_all(dir_, ec);
    } else {
      for (const auto& e : std::filesystem::directory_iterator(dir_, ec))
        std::filesystem::remove_all(e.path(), ec);
    }
  }

  // SIGTERM and wait; the exit status and how long the shutdown took.
  std::pair<int, double> stop() {
    if (pid_ <= 0) return {exit_status_, 0.0};
    const auto start = Clock::now();
    kill(pid_, SIGTERM);
    int status = 0;
    waitpid(pid_, &status, 0);
    pid_ = -1;
    if (reader_.joinable()) reader_.join();
    if (stdout_) fclose(stdout_);
    stdout_ = nullptr;
    exit_status_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    return {exit_status_, std::chrono::duration<double>(Clock::now() - start).count()};
  }

  unsigned short port() const { return port_; }
  pid_t pid() const { return pid_; }
  std::string db_path() const { return dir_ + "/bead.db"; }
  const std::string& admin_password() const { return password_; }
  std::uintmax_t db_bytes() const {
    std::uintmax_t total = 0;
    std::error_code ec;
    for (const auto& e : std::filesystem::directory_iterator(dir_, ec))
      if (e.is_regular_file(ec)) total += e.file_size(ec);
    return total;
  }

 private:
  bool own_dir_ = true;
  std::string dir_;
  pid_t pid_ = -1;
  FILE* stdout_ = nullptr;
  unsigned short port_ = 0;
  std::string password_;
  std::string log_tail_;
  std::thread reader_;
  int exit_status_ = -1;
};

struct HttpAnswer {
  int status = 0;
  std::string body;
};

// One keep-alive connection; reconnects when the server closed it.
class HttpClient {
 public:
  explicit HttpClient(unsigned short port) : port_(port) {}

  HttpAnswer request(http::verb verb, const std::string& target, const std::string& body = "",
                     const std::string& token = "") {
    for (int attempt = 0; attempt < 2; ++attempt) {
      try {
        if (!stream_) connect();
        http::request<http::string_body> req{verb, target, 11};
        req.set(http::field::host, "127.0.0.1");
        req.keep_alive(true);
        if (!token.empty()) req.set(http::field::authorization, "Bearer " + token);
        if (!body.empty()) {
          req.set(http::field::content_type, "application/json");
          req.body() = body;
        }
        req.prepare_payload();
        http::write(*stream_, req);
        beast::flat_buffer buffer;
        http::response_parser<http::string_body> parser;
        parser.body_limit(64 * 1024 * 1024);
        http::read(*stream_, buffer, parser);
        auto res = parser.release();
        if (!res.keep_alive()) stream_.reset();
        return HttpAnswer{static_cast<int>(res.result_int()), res.body()};
      } catch (const std::exception&) {
        stream_.reset();
        if (attempt == 1) throw;
      }
    }
    return {};
  }

  nlohmann::json json(http::verb verb, const std::string& target, int expect,
                      const nlohmann::json& body = nullptr, const std::string& token = "") {
    const auto answer = request(verb, target, body.is_null() ? "" : body.dump(), token);
    if (answer.status != expect)
      fail(std::string(http::to_string(verb)) + " " + target + ": HTTP " +
           std::to_string(answer.status) + " " + answer.body.substr(0, 300));
    return nlohmann::json::parse(answer.body);
  }

 private:
  void connect() {
    stream_ = std::make_unique<beast::tcp_stream>(ioc_);
    stream_->connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), port_));
    stream_->socket().set_option(tcp::no_delay(true));
  }
  net::io_context ioc_;
  unsigned short port_;
  std::unique_ptr<beast::tcp_stream> stream_;
};

inline std::string login(HttpClient& http, const std::string& password) {
  return http.json(http::verb::post, "/api/auth/login", 200,
                   {{"username", "admin"}, {"password", password}})["token"];
}

// The newest t_s of a telemetry frame (compact JSON, keys sorted), or -1 for other frames.
inline double newest_t_s(std::string_view frame) {
  if (frame.find("\"type\":\"telemetry\"") == std::string_view::npos) return -1.0;
  const auto start = frame.find("\"t_s\":[");
  if (start == std::string_view::npos) return -1.0;
  const auto end = frame.find(']', start);
  if (end == std::string_view::npos) return -1.0;
  auto comma = frame.rfind(',', end);
  if (comma == std::string_view::npos || comma < start) comma = start + 6;
  return std::strtod(std::string(frame.substr(comma + 1, end - comma - 1)).c_str(), nullptr);
}

// WebSocket subscribers on one io thread. Each records (receive time, newest t_s) of every
// telemetry frame while recording() is on.
class Subscribers {
 public:
  struct Frame {
    std::int64_t received_ns;
    double t_s;
  };

  Subscribers() : work_(net::make_work_guard(ioc_)) {
    thread_ = std::thread([this] { ioc_.run(); });
  }
  ~Subscribers() {
    for (auto& c : clients_) {
      net::post(ioc_, [c] {
        beast::error_code ec;
        c->ws.next_layer().socket().close(ec);
      });
    }
    work_.reset();
    ioc_.stop();
    thread_.join();
  }

  // Connects a subscriber of session `id` (blocking until it is open); returns its index.
  std::size_t add(unsigned short port, const std::string& token, std::int64_t id) {
    auto c = std::make_shared<Client>(ioc_);
    c->frames.reserve(8192);
    c->ws.next_layer().connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), port));
    c->ws.next_layer().socket().set_option(tcp::no_delay(true));
    c->ws.set_option(websocket::stream_base::decorator([token](websocket::request_type& req) {
      req.set(http::field::authorization, "Bearer " + token);
    }));
    c->ws.handshake("127.0.0.1", "/ws/sessions/" + std::to_string(id));
    c->ws.next_layer().expires_never();
    {
      std::lock_guard lock(mutex_);
      clients_.push_back(c);
    }
    net::post(ioc_, [this, c] { read(c); });
    return clients_.size() - 1;
  }

  void recording(bool on) { recording_.store(on); }
  std::size_t size() const { return clients_.size(); }
  // Call with recording off.
  const std::vector<Frame>& frames(std::size_t i) const { return clients_[i]->frames; }
  std::uint64_t messages() const { return messages_.load(); }
  void clear() {
    for (auto& c : clients_) c->frames.clear();
  }

 private:
  struct Client {
    explicit Client(net::io_context& ioc) : ws(ioc) {}
    websocket::stream<beast::tcp_stream> ws;
    beast::flat_buffer buffer;
    std::vector<Frame> frames;
  };

  void read(const std::shared_ptr<Client>& c) {
    c->ws.async_read(c->buffer, [this, c](beast::error_code ec, std::size_t) {
      if (ec) return;
      const auto received = now_ns();
      messages_.fetch_add(1, std::memory_order_relaxed);
      if (recording_.load(std::memory_order_relaxed)) {
        const auto data = c->buffer.cdata();
        const double t =
            newest_t_s(std::string_view(static_cast<const char*>(data.data()), data.size()));
        if (t >= 0.0) c->frames.push_back(Frame{received, t});
      }
      c->buffer.consume(c->buffer.size());
      read(c);
    });
  }

  net::io_context ioc_;
  net::executor_work_guard<net::io_context::executor_type> work_;
  std::thread thread_;
  std::mutex mutex_;
  std::vector<std::shared_ptr<Client>> clients_;
  std::atomic<bool> recording_{false};
  std::atomic<std::uint64_t> messages_{0};
};

// GET /metrics as samples: "name{labels}" -> value.
class MetricsScrape {
 public:
  explicit MetricsScrape(const std::string& text) {
    std::istringstream in(text);
    std::string line;
    while (std::getline(in, line)) {
      if (line.empty() || line[0] == '#') continue;
      const auto space = line.rfind(' ');
      samples_.emplace_back(line.substr(0, space), std::strtod(line.c_str() + space + 1, nullptr));
    }
  }
  // Sum over the samples named `name` whose labels contain every `needle` ("le=\"+Inf\"").
  double sum(const std::string& name, const std::vector<std::string>& needles = {}) const {
    double total = 0;
    for (const auto& [key, value] : samples_) {
      const auto brace = key.find('{');
      if (key.substr(0, brace) != name) continue;
      if (std::all_of(needles.begin(), needles.end(),
                      [&](const std::string& n) { return key.find(n) != std::string::npos; }))
        total += value;
    }
    return total;
  }
  // A histogram summed over its series: le (s) -> cumulative count, +Inf as infinity.
  std::map<double, double> histogram(const std::string& name) const {
    std::map<double, double> out;
    const std::string bucket = name + "_bucket";
    for (const auto& [key, value] : samples_) {
      if (key.compare(0, bucket.size() + 1, bucket + "{") != 0) continue;
      const auto le = key.find("le=\"");
      if (le == std::string::npos) continue;
      const std::string bound = key.substr(le + 4, key.find('"', le + 4) - le - 4);
      out[bound == "+Inf" ? 1e300 : std::strtod(bound.c_str(), nullptr)] += value;
    }
    return out;
  }

 private:
  std::vector<std::pair<std::string, double>> samples_;
};

inline MetricsScrape scrape(HttpClient& http) {
  const auto answer = http.request(http::verb::get, "/metrics");
  if (answer.status != 200) fail("GET /metrics: HTTP " + std::to_string(answer.status));
  return MetricsScrape(answer.body);
}

// The q-quantile (upper bucket bound, s) of the difference of two cumulative histograms.
inline double histogram_quantile(const std::map<double, double>& before,
                                 const std::map<double, double>& after, double q) {
  double total = 0;
  for (const auto& [le, n] : after)
    total = std::max(total, n - (before.count(le) ? before.at(le) : 0));
  if (total <= 0) return 0;
  for (const auto& [le, n] : after) {
    const double below = n - (before.count(le) ? before.at(le) : 0);
    if (below >= q * total) return le;
  }
  return 1e300;
}

// Percentile of a sorted vector.
inline double percentile(const std::vector<double>& sorted, double q) {
  if (sorted.empty()) return 0;
  return sorted[static_cast<std::size_t>(q * static_cast<double>(sorted.size() - 1))];
}

// A plan that runs for much longer than any bench: passive reaches with a limp arm.
inline nlohmann::json long_plan() {
  return {{"exercises",
           {{{"kind", "point_to_point"},
             {"mode", "passive"},
             {"targets", {{0.12, 0, 0}, {0, 0.1, 0.05}}},
             {"return_to_start", true},
             {"duration_s", 1.5},
             {"repetitions", 100}}}}};
}

}  // namespace bead::bench
