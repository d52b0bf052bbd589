// A person's push and the screen's answer (docs/benchmarks.md "Patient screen latency"): the
// real `bead serve`, one realtime session whose patient is a person at a patient screen, and a
// WebSocket client on the screen's socket that, every 10 ms, sends an input frame and a ping
// of the same seq. Two round trips, side by side on one socket:
// - echo: the ping to its pong, answered by the socket's io thread (the bare round trip);
// - input: the input frame to the first telemetry frame whose `input_seq` is at least its seq
//   (the frame is read, the next tick applies it, the tick's sample goes out in the next
//   telemetry frame: what the person waits for before their push shows on the screen).
// Measured with no other session running, then with --others realtime sessions running.
//
// Run: build/tests/bench/screen_latency_bench [--seconds 20] [--others 50] [--bead build/bead]
// Prints a table; exits non-zero only when it could not run.
#include <boost/asio/steady_timer.hpp>
#include <deque>

#include "tests/bench/live_server.hpp"

using namespace bead::bench;

namespace {

// The integer after `"key":` in a compact JSON frame, or -1.
std::int64_t integer_after(std::string_view frame, std::string_view key) {
  const auto at = frame.find(key);
  if (at == std::string_view::npos) return -1;
  return std::strtoll(frame.data() + at + key.size(), nullptr, 10);
}

// The screen's socket: sends at 100 Hz from a timer, reads everything, one write in flight.
class Screen {
 public:
  Screen(unsigned short port, const std::string& token, std::int64_t session_id)
      : ws_(ioc_), timer_(ioc_) {
    beast::get_lowest_layer(ws_).connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), port));
    beast::get_lowest_layer(ws_).socket().set_option(tcp::no_delay(true));
    ws_.set_option(websocket::stream_base::decorator([token](websocket::request_type& req) {
      req.set(http::field::authorization, "Bearer " + token);
    }));
    ws_.handshake("127.0.0.1", "/ws/sessions/" + std::to_string(session_id) + "/patient");
    ws_.text(true);
    read();
    tick();
    thread_ = std::thread([this] { ioc_.run(); });
  }
  ~Screen() {
    net::post(ioc_, [this] {
      stopping_ = true;
      timer_.cancel();
      beast::error_code ec;
      beast::get_lowest_layer(ws_).socket().close(ec);
    });
    thread_.join();
  }

  struct Round {
    std::vector<double> echo_ms, input_ms;
    std::size_t inputs_sent = 0, frames_with_seq = 0, errors = 0;
  };
  // Starts a measurement; what it measured since the last one.
  Round take() {
    std::lock_guard lock(mutex_);
    Round r;
    r.errors = errors_;
    r.inputs_sent = sent_ns_.size();
    r.frames_with_seq = seen_.size();
    for (const auto& [seq, at] : pong_ns_)
      if (auto s = sent_ns_.find(seq); s != sent_ns_.end())
        r.echo_ms.push_back(1e-6 * static_cast<double>(at - s->second));
    // Each input: the first frame at or after it (frames arrive in order, seq never falls).
    auto frame = seen_.begin();
    for (const auto& [seq, at] : sent_ns_) {
      while (frame != seen_.end() && frame->first < seq) ++frame;
      if (frame == seen_.end()) break;
      r.input_ms.push_back(1e-6 * static_cast<double>(frame->second - at));
    }
    sent_ns_.clear();
    pong_ns_.clear();
    seen_.clear();
    errors_ = 0;
    return r;
  }

 private:
  void tick() {
    if (stopping_) return;
    const std::int64_t seq = next_seq_++;
    {
      std::lock_guard lock(mutex_);
      sent_ns_[seq] = now_ns();
    }
    // A small push to the patient's right, varying so the frames are not all alike.
    const double fy = 2.0 + static_cast<double>(seq % 7);
    queue("{\"type\":\"input\",\"seq\":" + std::to_string(seq) + ",\"force_n\":[0," +
          std::to_string(fy) + ",0]}");
    queue("{\"type\":\"ping\",\"seq\":" + std::to_string(seq) + "}");
    timer_.expires_at(start_ + std::chrono::milliseconds(10 * (seq + 1)));
    timer_.async_wait([this](beast::error_code ec) {
      if (!ec) tick();
    });
  }

  void queue(std::string text) {
    outbox_.push_back(std::move(text));
    if (outbox_.size() == 1) write();
  }
  void write() {
    ws_.async_write(net::buffer(outbox_.front()), [this](beast::error_code ec, std::size_t) {
      if (ec) return;
      outbox_.pop_front();
      if (!outbox_.empty()) write();
    });
  }

  void read() {
    ws_.async_read(buffer_, [this](beast::error_code ec, std::size_t) {
      if (ec) return;
      const std::int64_t at = now_ns();
      const std::string text = beast::buffers_to_string(buffer_.data());
      buffer_.consume(buffer_.size());
      {
        std::lock_guard lock(mutex_);
        if (text.find("\"type\":\"pong\"") != std::string::npos) {
          pong_ns_[integer_after(text, "\"seq\":")] = at;
        } else if (text.find("\"type\":\"telemetry\"") != std::string::npos) {
          const std::int64_t seq = integer_after(text, "\"input_seq\":");
          if (seq >= 0) seen_.emplace_back(seq, at);
        } else if (text.find("\"type\":\"error\"") != std::string::npos) {
          ++errors_;
        }
      }
      read();
    });
  }

  net::io_context ioc_;
  websocket::stream<beast::tcp_stream> ws_;
  net::steady_timer timer_;
  beast::flat_buffer buffer_;
  std::deque<std::string> outbox_;
  bool stopping_ = false;
  const Clock::time_point start_ = Clock::now();
  std::int64_t next_seq_ = 0;
  std::mutex mutex_;
  std::map<std::int64_t, std::int64_t> sent_ns_, pong_ns_;
  std::vector<std::pair<std::int64_t, std::int64_t>> seen_;  // (input_seq, arrival)
  std::size_t errors_ = 0;
  std::thread thread_;
};

struct Figures {
  double p50, p99, max;
};
Figures figures_of(std::vector<double> ms) {
  std::sort(ms.begin(), ms.end());
  return {percentile(ms, 0.5), percentile(ms, 0.99), ms.empty() ? 0.0 : ms.back()};
}

std::int64_t start_session(HttpClient& http, const std::string& token, std::int64_t patient,
                           const nlohmann::json& patient_model) {
  const auto session = http.json(http::verb::post, "/api/sessions", 201,
                                 {{"patient_id", patient},
                                  {"plan", long_plan()},
                                  {"patient_model", patient_model},
                                  {"pacing", "realtime"}},
                                 token);
  const std::int64_t id = session["id"];
  http.json(http::verb::post, "/api/sessions/" + std::to_string(id) + "/start", 200, nullptr,
            token);
  return id;
}

}  // namespace

int run_bench(int argc, char** argv) {
  double seconds = 20;
  std::size_t others = 50;
  std::string bead = default_bead_binary();
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--seconds") {
      seconds = std::stod(argv[i + 1]);
    } else if (a == "--others") {
      others = std::stoul(argv[i + 1]);
    } else if (a == "--bead") {
      bead = argv[i + 1];
    } else {
      fail("unknown option " + a + " (--seconds S --others N --bead PATH)");
    }
  }
  if (!std::filesystem::exists(bead)) fail("no bead binary at " + bead + " (--bead PATH)");
  std::printf("%s\n# screen_latency_bench --seconds %g --others %zu\n", machine_line().c_str(),
              seconds, others);

  ServerProcess server(bead, {});
  HttpClient http(server.port());
  const std::string token = login(http, server.admin_password());
  const std::int64_t patient =
      http.json(http::verb::post, "/api/patients", 201, {{"display_name", "SCREEN"}}, token)["id"];
  const std::int64_t person = start_session(http, token, patient, {{"kind", "human"}});
  const auto display =
      http.json(http::verb::post, "/api/sessions/" + std::to_string(person) + "/displays", 201,
                nullptr, token);
  Screen screen(server.port(), display["token"], person);
  std::this_thread::sleep_for(std::chrono::seconds(2));

  struct Phase {
    std::size_t others;
    Figures echo, input;
    Screen::Round round;
    double running, misses, cpu_cores;
    std::string load;
  };
  std::vector<Phase> phases;
  for (const std::size_t k : {std::size_t{0}, others}) {
    for (std::size_t i = 0; i < k; ++i)
      start_session(http, token, patient, {{"strength", 0}, {"seed", static_cast<int>(i + 1)}});
    std::this_thread::sleep_for(std::chrono::seconds(2));
    const std::string load = load_average();
    const auto before = scrape(http);
    const double cpu0 = process_cpu_s(server.pid());
    const auto t0 = Clock::now();
    (void)screen.take();
    std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
    auto round = screen.take();
    const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
    const double cpu = process_cpu_s(server.pid()) - cpu0;
    const auto after = scrape(http);
    phases.push_back(
        Phase{k, figures_of(round.echo_ms), figures_of(round.input_ms), std::move(round),
              after.sum("bead_control_worker_sessions"),
              after.sum("bead_deadline_misses_total") - before.sum("bead_deadline_misses_total"),
              cpu / wall, load});
  }
  const auto [status, took] = server.stop();

  std::printf(
      "\n| other sessions | echo p50 / p99 / max (ms) | input to screen p50 / p99 / max (ms) | "
      "input p99 vs echo p99 | inputs sent | measured | error frames | sessions running | tick "
      "deadline misses | server CPU (cores) | load before |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const auto& p : phases)
    std::printf(
        "| %zu | %.2f / %.2f / %.2f | %.2f / %.2f / %.2f | %.1f | %zu | %zu | %zu | %.0f | %.0f | "
        "%.2f | %s |\n",
        p.others, p.echo.p50, p.echo.p99, p.echo.max, p.input.p50, p.input.p99, p.input.max,
        p.input.p99 / std::max(1e-9, p.echo.p99), p.round.inputs_sent, p.round.input_ms.size(),
        p.round.errors, p.running, p.misses, p.cpu_cores, p.load.c_str());
  std::printf("# server exit status %d after %.2f s; load after: %s\n", status, took,
              load_average().c_str());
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
