// Export rate: a stored 10-minute session (600,000 samples at 1 kHz) read back as the telemetry
// CSV and as the JSON export through server/report/session_export (what GET .../export streams),
// beside the bare read of the same samples with db::Store::for_each_sample, in one run.
// Run: build/tests/bench/export_bench [samples]
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "db/recording_writer.hpp"
#include "db/store.hpp"
#include "server/json/plan_json.hpp"
#include "server/report/session_export.hpp"
#include "tests/unit/db/test_support.hpp"

using namespace bead;

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

int main(int argc, char** argv) {
  const std::int64_t n = argc > 1 ? std::atoll(argv[1]) : 600'000;
  const auto dir = std::filesystem::temp_directory_path() / "bead_export_bench";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string db_path = (dir / "bead.db").string();
  std::int64_t session_id = 0;
  {
    auto store = db::Store::open(db_path);
    if (!store) {
      std::fprintf(stderr, "cannot open %s: %s\n", db_path.c_str(), store.error().message.c_str());
      return 1;
    }
    db::NewPatient p;
    p.display_name = "bench";
    db::NewSession s;
    s.patient_id = store->create_patient(p)->id;
    s.plan_json = server::demo_plan_json().dump();
    session_id = store->create_session(s)->id;
    db::RecordingWriter writer(db_path);
    std::vector<engine::Sample> batch;
    for (std::int64_t k = 0; k < n; ++k) {
      batch.push_back(db::testing::make_sample(k));
      if (batch.size() == 1000 || k + 1 == n) {
        while (!writer.submit_samples(session_id, batch)) writer.flush();
        batch.clear();
      }
    }
    writer.finish_session(session_id);
    if (!writer.flush()) return 1;
  }

  std::printf("# export of %lld stored samples\n", static_cast<long long>(n));
  std::printf("| %-30s | %12s | %10s | %10s |\n", "path", "samples/s", "MB/s", "vs bare");
  std::printf("|%s|%s|%s|%s|\n", std::string(32, '-').c_str(), std::string(14, '-').c_str(),
              std::string(12, '-').c_str(), std::string(12, '-').c_str());
  double bare_rate = 0.0;
  {
    auto store = db::Store::open(db_path);
    const auto t0 = std::chrono::steady_clock::now();
    std::int64_t count = 0;
    double sink = 0.0;
    if (!store->for_each_sample(session_id, [&](const engine::Sample& s) {
          ++count;
          sink += s.t_s;
        }))
      return 1;
    const double secs = seconds_since(t0);
    bare_rate = static_cast<double>(count) / secs;
    std::printf("| %-30s | %12.0f | %10s | %10.2f |\n", "Store::for_each_sample (bare)", bare_rate,
                "-", 1.0);
    if (sink < 0) std::printf("%f\n", sink);
  }
  for (const auto format : {server::ExportFormat::csv, server::ExportFormat::json}) {
    server::ExportRequest request{session_id, format, server::ExportTable::telemetry};
    const auto t0 = std::chrono::steady_clock::now();
    auto stream = server::open_session_export(db_path, request, engine::RobotConfig{});
    if (!stream) return 1;
    std::string piece;
    std::size_t bytes = 0;
    for (;;) {
      piece.clear();
      auto more = (*stream)->next(piece);
      if (!more) return 1;
      bytes += piece.size();
      if (!*more) break;
    }
    const double secs = seconds_since(t0);
    const double rate = static_cast<double>(n) / secs;
    std::printf("| %-30s | %12.0f | %10.1f | %10.2f |\n",
                format == server::ExportFormat::csv ? "export CSV (telemetry)" : "export JSON",
                rate, static_cast<double>(bytes) / secs / 1e6, rate / bare_rate);
  }
  std::filesystem::remove_all(dir);
  return 0;
}
