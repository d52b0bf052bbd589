// WebSocket fan-out (issue 10, docs/benchmarks.md "WebSocket fan-out"): the real `bead serve`,
// one realtime session, watched first by 1 subscriber (the baseline) and then by 50, each
// phase for the same time in one run: telemetry frames delivered per second (50 Hz frames: the
// most is 50 per subscriber), frames dropped, and the server's CPU time (user + system, in
// cores) and per delivered frame.
//
// Run: build/tests/bench/fanout_bench [--seconds 20] [--subscribers 50] [--bead build/bead]
// Prints a table; exits non-zero only when it could not run.
#include "tests/bench/live_server.hpp"

using namespace bead::bench;

int run_bench(int argc, char** argv) {
  double seconds = 20;
  std::size_t subscribers = 50;
  std::string bead = default_bead_binary();
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--seconds") {
      seconds = std::stod(argv[i + 1]);
    } else if (a == "--subscribers") {
      subscribers = std::stoul(argv[i + 1]);
    } else if (a == "--bead") {
      bead = argv[i + 1];
    } else {
      fail("unknown option " + a + " (--seconds S --subscribers N --bead PATH)");
    }
  }
  if (!std::filesystem::exists(bead)) fail("no bead binary at " + bead + " (--bead PATH)");
  std::printf("%s\n# fanout_bench --seconds %g --subscribers %zu\n", machine_line().c_str(),
              seconds, subscribers);

  ServerProcess server(bead, {});
  HttpClient http(server.port());
  const std::string token = login(http, server.admin_password());
  const auto patient =
      http.json(http::verb::post, "/api/patients", 201, {{"display_name", "FANOUT"}}, token);
  const auto session = http.json(http::verb::post, "/api/sessions", 201,
                                 {{"patient_id", patient["id"]},
                                  {"plan", long_plan()},
                                  {"patient_model", {{"strength", 0}, {"seed", 1}}},
                                  {"pacing", "realtime"}},
                                 token);
  const std::int64_t id = session["id"];
  Subscribers subs;
  subs.add(server.port(), token, id);
  http.json(http::verb::post, "/api/sessions/" + std::to_string(id) + "/start", 200, nullptr,
            token);
  std::this_thread::sleep_for(std::chrono::seconds(2));

  struct Phase {
    std::size_t subscribers;
    double frames_per_s, per_subscriber, dropped, cpu_cores, cpu_us_per_frame, bench_cpu;
    std::string load;
  };
  std::vector<Phase> phases;
  for (const std::size_t k : {std::size_t{1}, subscribers}) {
    while (subs.size() < k) subs.add(server.port(), token, id);
    std::this_thread::sleep_for(std::chrono::seconds(1));
    const std::string load = load_average();
    const auto before = scrape(http);
    const double cpu0 = process_cpu_s(server.pid());
    const double own0 = own_cpu_s();
    subs.clear();
    const auto t0 = Clock::now();
    subs.recording(true);
    std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
    subs.recording(false);
    const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
    const double cpu = process_cpu_s(server.pid()) - cpu0;
    const double own = own_cpu_s() - own0;
    const auto after = scrape(http);
    std::size_t frames = 0;
    for (std::size_t i = 0; i < subs.size(); ++i) frames += subs.frames(i).size();
    phases.push_back(Phase{k, static_cast<double>(frames) / wall,
                           static_cast<double>(frames) / wall / static_cast<double>(k),
                           after.sum("bead_websocket_frames_dropped_total") -
                               before.sum("bead_websocket_frames_dropped_total"),
                           cpu / wall, frames > 0 ? 1e6 * cpu / static_cast<double>(frames) : 0,
                           own / wall, load});
  }
  const auto [status, took] = server.stop();

  std::printf(
      "\n| subscribers | telemetry frames/s delivered | per subscriber (of 50) | dropped | server "
      "CPU (cores) | server CPU per frame (us) | vs 1 subscriber: frames / CPU | bench CPU | "
      "load before |\n|---|---|---|---|---|---|---|---|---|\n");
  for (const auto& p : phases)
    std::printf("| %zu | %.0f | %.1f | %.0f | %.3f | %.1f | %.1f / %.2f | %.3f | %s |\n",
                p.subscribers, p.frames_per_s, p.per_subscriber, p.dropped, p.cpu_cores,
                p.cpu_us_per_frame, p.frames_per_s / std::max(1.0, phases[0].frames_per_s),
                p.cpu_cores / std::max(1e-9, phases[0].cpu_cores), p.bench_cpu, p.load.c_str());
  std::printf("# server exit status %d after %.2f s; load after: %s\n", status, took,
              load_average().c_str());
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
