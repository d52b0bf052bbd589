// Concurrent realtime sessions (issue 10, docs/benchmarks.md "Concurrent realtime sessions"):
// the real `bead serve` with N realtime sessions at 1 kHz, each recorded at full rate to SQLite
// and watched by one WebSocket subscriber (50 Hz frames), for growing N. For each N, after a
// warm-up, over the measured window:
//   a) the deadline-miss rate and the tick lateness (p50, p99, max) from GET /metrics,
//   c) the telemetry latency from each frame's newest sample's tick to its arrival at the
//      subscriber (each session's frames measured against its quickest one: see below),
//   b) then every session e-stopped, one after another while the others run: the latency from
//      the request's arrival to the first tick without a commanded force
//      (bead_estop_latency_seconds), and the client's round trip.
// Baseline, in the same run first: bare threads, one per worker, sleeping (and spinning, with
// --spin) to the same absolute 1 ms deadlines with SCHED_FIFO and no work, on the otherwise idle
// machine; their rate of late wake-ups, and of periods in which all were late at once (what
// workers that cover for each other cannot beat).
//
// Run: build/tests/bench/scale_bench [--seconds 60] [--sessions 25,50,100,150] [--warmup 3]
//      [--spin US] [--workers N] [--bead build/bead] [--server-arg ARG]... (to bead serve)
//      [--versus-arg ARG]... (each N once more right after, with these options too)
// Prints tables; exits non-zero only when it could not run.
//
// Telemetry latency: the client cannot read the server's clock for a tick, so for each session
// the offset (arrival - t_s) of its quickest frame stands for "no delay", and every frame's
// latency is its offset minus that. The figures are therefore low by that quickest frame's own
// latency (not measured: the pump drains every 5 ms at a phase that drifts against the frames,
// so some frame of each session goes out soon after its tick).
#include <pthread.h>
#include <sched.h>
#include <sys/prctl.h>

#include "tests/bench/live_server.hpp"

using namespace bead::bench;

namespace {

struct Options {
  double seconds = 60;
  double warmup = 3;
  std::vector<int> sessions = {25, 50, 100, 150};
  int spin_us = -1;  // -1: the server's default
  int workers = 0;
  std::vector<std::string> server_args;  // more options for bead serve
  std::vector<std::string> versus_args;  // each N again with these too, right after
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
    if (a == "--seconds") {
      o.seconds = std::stod(value());
    } else if (a == "--warmup") {
      o.warmup = std::stod(value());
    } else if (a == "--sessions") {
      o.sessions.clear();
      std::stringstream list(value());
      for (std::string n; std::getline(list, n, ',');) o.sessions.push_back(std::stoi(n));
    } else if (a == "--spin") {
      o.spin_us = std::stoi(value());
    } else if (a == "--workers") {
      o.workers = std::stoi(value());
    } else if (a == "--bead") {
      o.bead = value();
    } else if (a == "--server-arg") {
      o.server_args.push_back(value());
    } else if (a == "--versus-arg") {
      o.versus_args.push_back(value());
    } else {
      fail("unknown option " + a +
           " (--seconds S --warmup S --sessions N,N,... --spin US --workers N --bead PATH "
           "--server-arg ARG... --versus-arg ARG...)");
    }
  }
  return o;
}

struct Baseline {
  double miss_rate = 0, p50_us = 0, p99_us = 0, max_us = 0;
  double all_late_rate = 0;  // periods in which every loop was late at once
  int loops = 0;
  bool fifo = false;
};

// What the control workers' wait allows at best: no work, the same wait, one loop per worker on
// one grid of periods. A pool whose workers cover for each other misses a period only when all
// of them are stalled in it: the all-late rate is its floor, the single loop's rate that of a
// worker on its own.
Baseline bare_loops(double seconds, int spin_us, int loops) {
  Baseline b;
  b.loops = loops;
  const auto n = static_cast<std::size_t>(seconds * 1000);
  std::vector<std::vector<double>> late(static_cast<std::size_t>(loops), std::vector<double>(n));
  std::atomic<bool> fifo{true};
  const auto start = Clock::now() + std::chrono::milliseconds(20);
  std::vector<std::thread> threads;
  for (int l = 0; l < loops; ++l)
    threads.emplace_back([&, l] {
      prctl(PR_SET_TIMERSLACK, 1UL, 0UL, 0UL, 0UL);
      sched_param param{};
      param.sched_priority = 50;
      if (pthread_setschedparam(pthread_self(), SCHED_FIFO, &param) != 0) fifo = false;
      auto due = start;
      for (std::size_t i = 0; i < n; ++i) {
        due += std::chrono::milliseconds(1);
        if (spin_us > 0) {
          const auto wake = due - std::chrono::microseconds(spin_us);
          if (Clock::now() < wake) std::this_thread::sleep_until(wake);
          while (Clock::now() < due) {
          }
        } else {
          std::this_thread::sleep_until(due);
        }
        late[static_cast<std::size_t>(l)][i] =
            std::chrono::duration<double, std::micro>(Clock::now() - due).count();
      }
    });
  for (auto& t : threads) t.join();
  std::size_t missed = 0, all_late = 0;
  std::vector<double> every;
  every.reserve(n * late.size());
  for (std::size_t i = 0; i < n; ++i) {
    std::size_t late_now = 0;
    for (const auto& loop : late) {
      every.push_back(loop[i]);
      if (loop[i] > 1000.0) ++late_now;
    }
    missed += late_now;
    if (late_now == late.size()) ++all_late;
  }
  std::sort(every.begin(), every.end());
  b.fifo = fifo;
  b.miss_rate = static_cast<double>(missed) / static_cast<double>(every.size());
  b.all_late_rate = static_cast<double>(all_late) / static_cast<double>(n);
  b.p50_us = percentile(every, 0.5);
  b.p99_us = percentile(every, 0.99);
  b.max_us = every.back();
  return b;
}

struct Row {
  int n = 0;
  std::string variant;  // the --versus-arg options it ran with, or empty
  double ticks = 0, expected = 0, misses = 0, miss_rate = 0, covered = 0;
  double late_p50 = 0, late_p99 = 0, late_max = 0;
  double wake_p50 = 0, wake_p99 = 0, wake_max = 0;  // the workers' wake-ups
  double tel_p50 = 0, tel_p99 = 0, tel_max = 0, frames_per_s = 0;
  double estop_p50 = 0, estop_p99 = 0, estop_max = 0, estop_count = 0, rtt_p99 = 0;
  double server_cpu = 0, client_cpu = 0, dropped = 0, ring_overflow = 0, writer_overflow = 0;
  double shutdown_s = 0, db_mb = 0, load_before = 0;
  int exit_status = 0;
  std::string load;
};

std::string ratio(double x, double base) {
  if (base <= 0) return "-";
  char b[32];
  std::snprintf(b, sizeof b, "%.2f", x / base);
  return b;
}

std::string fmt_us(double seconds) {
  char b[32];
  std::snprintf(b, sizeof b, "%.0f", seconds * 1e6);
  return b;
}

Row run(const Options& o, int n, const std::vector<std::string>& versus) {
  Row row;
  row.n = n;
  for (const auto& a : versus) row.variant += (row.variant.empty() ? "" : " ") + a;
  row.load = load_average();
  std::vector<std::string> args;
  if (o.spin_us >= 0) args = {"--control-spin-us", std::to_string(o.spin_us)};
  if (o.workers > 0) {
    args.push_back("--control-workers");
    args.push_back(std::to_string(o.workers));
  }
  args.insert(args.end(), o.server_args.begin(), o.server_args.end());
  args.insert(args.end(), versus.begin(), versus.end());
  ServerProcess server(o.bead, args);
  HttpClient http(server.port());
  const std::string token = login(http, server.admin_password());
  const auto patient =
      http.json(http::verb::post, "/api/patients", 201, {{"display_name", "SCALE"}}, token);
  std::vector<std::int64_t> ids;
  for (int i = 0; i < n; ++i) {
    const auto s = http.json(http::verb::post, "/api/sessions", 201,
                             {{"patient_id", patient["id"]},
                              {"plan", long_plan()},
                              {"patient_model", {{"strength", 0}, {"seed", i}}},
                              {"pacing", "realtime"}},
                             token);
    ids.push_back(s["id"]);
  }
  Subscribers subs;
  for (const auto id : ids) subs.add(server.port(), token, id);
  for (const auto id : ids)
    http.json(http::verb::post, "/api/sessions/" + std::to_string(id) + "/start", 200, nullptr,
              token);
  std::this_thread::sleep_for(std::chrono::duration<double>(o.warmup));

  const auto before = scrape(http);
  const double cpu0 = process_cpu_s(server.pid());
  const double own0 = own_cpu_s();
  const auto t0 = Clock::now();
  subs.clear();
  subs.recording(true);
  std::this_thread::sleep_for(std::chrono::duration<double>(o.seconds));
  subs.recording(false);
  const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
  const auto after = scrape(http);
  row.server_cpu = (process_cpu_s(server.pid()) - cpu0) / wall;
  row.client_cpu = (own_cpu_s() - own0) / wall;

  const std::vector<std::string> rt = {"pacing=\"realtime\""};
  row.ticks = after.sum("bead_ticks_total", rt) - before.sum("bead_ticks_total", rt);
  row.expected = static_cast<double>(n) * wall * 1000.0;
  row.misses = after.sum("bead_deadline_misses_total") - before.sum("bead_deadline_misses_total");
  row.miss_rate = row.misses / std::max(1.0, row.ticks);
  row.covered =
      after.sum("bead_worker_covered_ticks_total") - before.sum("bead_worker_covered_ticks_total");
  const auto hb = before.histogram("bead_tick_lateness_seconds");
  const auto ha = after.histogram("bead_tick_lateness_seconds");
  row.late_p50 = histogram_quantile(hb, ha, 0.5);
  row.late_p99 = histogram_quantile(hb, ha, 0.99);
  row.late_max = histogram_quantile(hb, ha, 1.0);
  const auto wb = before.histogram("bead_worker_wake_lateness_seconds");
  const auto wa = after.histogram("bead_worker_wake_lateness_seconds");
  row.wake_p50 = histogram_quantile(wb, wa, 0.5);
  row.wake_p99 = histogram_quantile(wb, wa, 0.99);
  row.wake_max = histogram_quantile(wb, wa, 1.0);
  row.dropped = after.sum("bead_websocket_frames_dropped_total") -
                before.sum("bead_websocket_frames_dropped_total");
  row.ring_overflow = after.sum("bead_telemetry_ring_overflow_samples_total");
  row.writer_overflow = after.sum("bead_writer_overflow_samples_total");

  std::vector<double> latency;
  std::size_t frames = 0;
  for (std::size_t i = 0; i < subs.size(); ++i) {
    const auto& f = subs.frames(i);
    frames += f.size();
    if (f.empty()) continue;
    double quickest = 1e300;
    for (const auto& x : f)
      quickest = std::min(quickest, static_cast<double>(x.received_ns) * 1e-9 - x.t_s);
    for (const auto& x : f)
      latency.push_back(static_cast<double>(x.received_ns) * 1e-9 - x.t_s - quickest);
  }
  std::sort(latency.begin(), latency.end());
  row.tel_p50 = percentile(latency, 0.5);
  row.tel_p99 = percentile(latency, 0.99);
  row.tel_max = latency.empty() ? 0 : latency.back();
  row.frames_per_s = static_cast<double>(frames) / wall;

  std::vector<double> rtt;
  for (const auto id : ids) {
    const auto t = Clock::now();
    http.json(http::verb::post, "/api/sessions/" + std::to_string(id) + "/estop", 200, nullptr,
              token);
    rtt.push_back(std::chrono::duration<double>(Clock::now() - t).count());
  }
  std::sort(rtt.begin(), rtt.end());
  row.rtt_p99 = percentile(rtt, 0.99);
  // The pump records each e-stop when its session has run out (0.2 s) and been drained.
  for (int i = 0; i < 100; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    if (scrape(http).sum("bead_estop_latency_seconds_count") >= n) break;
  }
  const auto estops = scrape(http);
  row.estop_count = estops.sum("bead_estop_latency_seconds_count");
  row.estop_p50 = estops.sum("bead_estop_latency_seconds", {"quantile=\"0.5\""});
  row.estop_p99 = estops.sum("bead_estop_latency_seconds", {"quantile=\"0.99\""});
  row.estop_max = estops.sum("bead_estop_latency_seconds", {"quantile=\"1\""});
  row.db_mb = static_cast<double>(server.db_bytes()) / 1e6;
  const auto [status, took] = server.stop();
  row.exit_status = status;
  row.shutdown_s = took;
  return row;
}

}  // namespace

int run_bench(int argc, char** argv) {
  const Options o = parse(argc, argv);
  if (!std::filesystem::exists(o.bead)) fail("no bead binary at " + o.bead + " (--bead PATH)");
  std::printf("%s\n", machine_line().c_str());
  std::string extra;
  for (const auto& a : o.server_args) extra += " --server-arg " + a;
  for (const auto& a : o.versus_args) extra += " --versus-arg " + a;
  std::printf("# scale_bench --seconds %g --warmup %g --spin %d --workers %d%s\n", o.seconds,
              o.warmup, o.spin_us, o.workers, extra.c_str());

  const int base_spin = o.spin_us > 0 ? o.spin_us : 0;
  const int loops = o.workers > 0
                        ? o.workers
                        : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const Baseline b = bare_loops(o.seconds, base_spin, loops);
  std::printf(
      "\nbaseline: %d bare 1 kHz %s loops side by side (one per worker), %g s, %s, no work: late "
      "by more than a period %.3f%% of wake-ups, all %d late in the same period %.3f%% of periods; "
      "lateness p50 %.0f us, p99 %.0f us, max %.0f us\n",
      b.loops, base_spin > 0 ? "sleep+spin" : "sleep", o.seconds,
      b.fifo ? "SCHED_FIFO" : "normal priority", 100 * b.miss_rate, b.loops, 100 * b.all_late_rate,
      b.p50_us, b.p99_us, b.max_us);

  std::vector<Row> rows;
  for (const int n : o.sessions) {
    for (const bool versus : {false, true}) {
      if (versus && o.versus_args.empty()) continue;
      rows.push_back(run(o, n, versus ? o.versus_args : std::vector<std::string>{}));
      const Row& r = rows.back();
      std::fprintf(stderr, "N=%d%s%s done (miss rate %.4f%%, load %s)\n", n, versus ? " " : "",
                   r.variant.c_str(), 100 * r.miss_rate, r.load.c_str());
    }
  }

  std::printf(
      "\n| N | ticks (%% of N kHz) | covered by a peer | deadline misses | miss rate | vs baseline "
      "(one loop / all late) | lateness p50 / "
      "p99 "
      "/ max (us) | worker wake-up lateness p50 / p99 / max (us) | telemetry latency p50 / p99 / "
      "max (ms) | frames/s | e-stop p50 / p99 / max "
      "(ms), n | e-stop round trip p99 (ms) | server CPU (cores) | bench CPU | frames dropped | "
      "load before |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  int largest = 0;
  for (const Row& r : rows) {
    std::printf(
        "| %d%s%s | %.0f (%.1f%%) | %.0f | %.0f | %.4f%% | %s / %s | %s / %s / %s | %s / %s / %s | "
        "%.1f / %.1f / "
        "%.1f | %.0f | "
        "%.2f / %.2f / %.2f, %.0f | %.2f | %.2f | %.2f | %.0f | %s |\n",
        r.n, r.variant.empty() ? "" : " ", r.variant.c_str(), r.ticks,
        100 * r.ticks / std::max(1.0, r.expected), r.covered, r.misses, 100 * r.miss_rate,
        ratio(r.miss_rate, b.miss_rate).c_str(), ratio(r.miss_rate, b.all_late_rate).c_str(),
        fmt_us(r.late_p50).c_str(), fmt_us(r.late_p99).c_str(), fmt_us(r.late_max).c_str(),
        fmt_us(r.wake_p50).c_str(), fmt_us(r.wake_p99).c_str(), fmt_us(r.wake_max).c_str(),
        1e3 * r.tel_p50, 1e3 * r.tel_p99, 1e3 * r.tel_max, r.frames_per_s, 1e3 * r.estop_p50,
        1e3 * r.estop_p99, 1e3 * r.estop_max, r.estop_count, 1e3 * r.rtt_p99, r.server_cpu,
        r.client_cpu, r.dropped, r.load.c_str());
    if (r.variant.empty() && r.miss_rate <= 0.001 && r.n > largest) largest = r.n;
  }
  std::printf(
      "\nlargest N with a miss rate of at most 0.1%%: %s\n"
      "(ring overflows / writer overflows / exit status / shutdown s / database MB per N:",
      largest > 0 ? std::to_string(largest).c_str() : "none");
  for (const Row& r : rows)
    std::printf(" N=%d%s %.0f/%.0f/%d/%.2f/%.0f", r.n, r.variant.empty() ? "" : "'",
                r.ring_overflow, r.writer_overflow, r.exit_status, r.shutdown_s, r.db_mb);
  std::printf(")\n# load after: %s\n", load_average().c_str());
  return 0;
}

int main(int argc, char** argv) {
  // A failure (the server refused, a connection broke) ends the bench with a message; the
  // server child is stopped by its destructor on the way out.
  try {
    return run_bench(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: could not run: %s\n", argv[0], e.what());
    return 1;
  }
}
