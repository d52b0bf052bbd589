// Telemetry ingest (issue 7): db::RecordingWriter against a bare SQLite loop, in one run.
//
// The samples are those of simulated sessions (fast pacing, a patient with tremor; 60 s of each
// simulated, longer recordings repeat them with the session times the engine would give), the
// same for both contenders, each run on a fresh database file in a temporary directory:
//   bare    the rows the writer writes, prepared beforehand (the same encoded BLOBs, in the
//           same order), inserted with one prepared INSERT, one transaction per batch of as many
//           blocks as the writer committed per transaction on average in the run before it, on a
//           connection opened like the writer's;
//   writer  RecordingWriter: the samples submitted round-robin over the sessions in pump-sized
//           pieces (a pump that keeps at most 400k samples waiting), then flush(); timed from the
//           first submit to the flush's return (everything committed), and, as a second figure,
//           from its first commit on (without the first batch interval's wait).
// The contenders alternate (writer, bare, writer, bare, ...); the table shows the medians and
// the CPU time of the process. Then the stored size (database file after a TRUNCATE
// checkpoint) and the export rate (db::Store::for_each_sample over every session, on a fresh
// connection), and the codec alone.
//
// Run: build/tests/bench/ingest_bench [seconds_per_session=300] [sessions=8] [piece=50] [reps=5]
// Exits non-zero only when it could not run (a database error, samples lost).
#include <stdlib.h>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include "db/database.hpp"
#include "db/recording_writer.hpp"
#include "db/statement.hpp"
#include "db/store.hpp"
#include "db/telemetry_codec.hpp"
#include "db/transaction.hpp"
#include "engine/therapy/session.hpp"
#include "tests/unit/db/test_support.hpp"

using namespace bead;
using Clock = std::chrono::steady_clock;

namespace {

[[noreturn]] void fail(const std::string& what) {
  std::fprintf(stderr, "ingest_bench: %s\n", what.c_str());
  std::exit(1);
}

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

// The telemetry of one simulated session: `ticks` samples at 1 kHz, fast pacing. The first
// `simulated` ticks are simulated; the rest repeat them, with the session time the engine would
// give them (ticks * dt), so a long recording costs no long simulation.
std::vector<engine::Sample> record(std::size_t ticks, std::size_t simulated, std::uint64_t seed) {
  engine::Exercise e;
  e.targets = {Eigen::Vector3d(0.12, 0, 0), Eigen::Vector3d(0, 0.1, 0.05),
               Eigen::Vector3d(-0.08, 0.04, 0)};
  e.return_to_start = true;
  e.duration_s = 1.5;
  e.repetitions = 1000;
  engine::SessionConfig config;
  config.pacing = engine::Pacing::fast;
  engine::PatientModel patient;
  patient.strength = 0.6;
  patient.seed = seed;
  patient.tremor.amplitude_n = 1.0;
  patient.tremor.frequency_hz = 5.0;
  engine::Session session(config, engine::MovementSchedule::from_plan(engine::Plan{{e}}), patient);
  session.attach();
  (void)session.request(engine::SessionCommand::start);
  simulated = std::max<std::size_t>(1, std::min(simulated, ticks));
  std::vector<engine::Sample> out;
  out.reserve(ticks);
  engine::Sample sample;
  engine::TrialRecord trial;
  engine::SessionEvent event;
  while (out.size() < simulated) {
    session.tick();
    while (out.size() < simulated && session.samples().pop(sample)) out.push_back(sample);
    while (session.trials().pop(trial)) {
    }
    while (session.events().pop(event)) {
    }
  }
  const double dt = 1.0 / config.control_rate_hz;
  for (std::size_t k = simulated; k < ticks; ++k) {
    out.push_back(out[k % simulated]);
    out.back().t_s = static_cast<double>(k) * dt;
  }
  return out;
}

struct Fixture {
  std::string path;
  std::vector<std::int64_t> session_ids;
};

// A fresh database file with one patient and `sessions` sessions.
Fixture make_database(const std::filesystem::path& dir, const std::string& name,
                      std::size_t sessions) {
  Fixture f;
  f.path = (dir / name).string();
  auto store = db::Store::open(f.path);
  if (!store) fail("opening " + f.path + ": " + store.error().message);
  auto patient = store->create_patient(
      db::NewPatient{"bench", 1960, "right", "", std::nullopt, "", std::nullopt, "unknown"});
  if (!patient) fail(patient.error().message);
  for (std::size_t s = 0; s < sessions; ++s) {
    db::NewSession ns;
    ns.patient_id = patient->id;
    ns.plan_json = "{}";
    ns.pacing = "fast";
    auto created = store->create_session(ns);
    if (!created) fail(created.error().message);
    f.session_ids.push_back(created->id);
  }
  return f;
}

struct Row {
  std::size_t session = 0;
  std::int64_t seq = 0;
  double t0_s = 0.0;
  std::int64_t count = 0;
  std::vector<std::uint8_t> blob;
};

// The rows the writer writes for the submissions of run_writer: blocks of `chunk` samples of
// each session, round-robin over the sessions (the writer takes them in runs of one session's
// queue buffer; the rows are the same).
std::vector<Row> make_rows(const std::vector<std::vector<engine::Sample>>& data,
                           std::size_t chunk) {
  std::vector<Row> rows;
  std::size_t longest = 0;
  for (const auto& d : data) longest = std::max(longest, d.size());
  for (std::size_t first = 0; first < longest; first += chunk) {
    for (std::size_t s = 0; s < data.size(); ++s) {
      if (first >= data[s].size()) continue;
      const auto block = std::span(data[s]).subspan(first, std::min(chunk, data[s].size() - first));
      Row row;
      row.session = s;
      row.seq = static_cast<std::int64_t>(first / chunk);
      row.t0_s = block.front().t_s;
      row.count = static_cast<std::int64_t>(block.size());
      row.blob = db::pack_samples(block);
      rows.push_back(std::move(row));
    }
  }
  return rows;
}

// The pump keeps at most this many samples waiting in the writer (a real pump is bounded by the
// sessions' rings and their rate). More than two batch intervals' worth at the rates measured,
// so the bound does not cap them.
constexpr std::size_t kMaxAhead = 400'000;

double cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

struct Run {
  double seconds = 0.0;      // wall time, first insert / submit to the last commit
  double cpu_seconds = 0.0;  // of the whole process (for the writer: pump and writer thread)
  double blocks_per_batch = 0.0;
  double sustained = 0.0;    // writer: samples/s from its first commit to its last
  std::uint64_t blocks = 0;  // writer: telemetry rows written
};

Run run_bare(const Fixture& f, const std::vector<Row>& rows, std::size_t blocks_per_tx) {
  // Opened like the writer's own connection (Database::open: WAL, synchronous=NORMAL, foreign
  // keys; the writer sets nothing more).
  auto database = db::Database::open(f.path);
  if (!database) fail(database.error().message);
  db::Connection& c = database->connection();
  auto insert = c.prepare(
      "INSERT INTO telemetry (session_id, seq, t0_s, sample_count, data) "
      "VALUES (?1, ?2, ?3, ?4, ?5)",
      /*persistent=*/true);
  if (!insert) fail(insert.error().message);
  const double cpu0 = cpu_seconds();
  const auto start = Clock::now();
  std::size_t batches = 0;
  for (std::size_t first = 0; first < rows.size(); first += blocks_per_tx) {
    auto tx = db::Transaction::begin(c);
    if (!tx) fail(tx.error().message);
    const std::size_t last = std::min(rows.size(), first + blocks_per_tx);
    for (std::size_t i = first; i < last; ++i) {
      const Row& r = rows[i];
      insert->reset();
      insert->bind_int64(1, f.session_ids[r.session]);
      insert->bind_int64(2, r.seq);
      insert->bind_double(3, r.t0_s);
      insert->bind_int64(4, r.count);
      insert->bind_blob(5, r.blob);
      if (auto status = insert->run(); !status) fail(status.error().message);
    }
    insert->reset();
    if (auto status = tx->commit(); !status) fail(status.error().message);
    ++batches;
  }
  Run run;
  run.seconds = seconds_since(start);
  run.cpu_seconds = cpu_seconds() - cpu0;
  run.blocks_per_batch =
      static_cast<double>(rows.size()) / static_cast<double>(std::max<std::size_t>(1, batches));
  return run;
}

Run run_writer(const Fixture& f, const std::vector<std::vector<engine::Sample>>& data,
               std::size_t piece, std::size_t total) {
  auto writer = db::RecordingWriter::open(f.path);
  if (!writer) fail(writer.error().message);
  db::RecordingWriter& w = **writer;
  std::size_t longest = 0;
  for (const auto& d : data) longest = std::max(longest, d.size());
  std::uint64_t first_committed = 0;
  Clock::time_point first_commit;
  const double cpu0 = cpu_seconds();
  const auto start = Clock::now();
  for (std::size_t first = 0; first < longest; first += piece) {
    for (;;) {
      if (first_committed == 0) {
        if (const auto c = w.stats().committed_samples; c > 0) {
          first_committed = c;
          first_commit = Clock::now();
        }
      }
      if (w.queued_samples() <= kMaxAhead) break;
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
    for (std::size_t s = 0; s < data.size(); ++s) {
      if (first >= data[s].size()) continue;
      const auto part = std::span(data[s]).subspan(first, std::min(piece, data[s].size() - first));
      if (!w.submit_samples(f.session_ids[s], part)) fail("a submission overflowed the queue");
    }
  }
  if (auto status = w.flush(); !status) fail(status.error().message);
  const auto end = Clock::now();
  Run run;
  run.seconds = std::chrono::duration<double>(end - start).count();
  run.cpu_seconds = cpu_seconds() - cpu0;
  const auto stats = w.stats();
  if (stats.committed_samples != total) {
    fail("the writer committed " + std::to_string(stats.committed_samples) + " of " +
         std::to_string(total) + " samples");
  }
  run.blocks_per_batch = static_cast<double>(stats.committed_blocks) /
                         static_cast<double>(std::max<std::uint64_t>(1, stats.committed_batches));
  run.blocks = stats.committed_blocks;
  if (first_committed > 0 && first_committed < total) {
    run.sustained = static_cast<double>(total - first_committed) /
                    std::chrono::duration<double>(end - first_commit).count();
  }
  return run;
}

// Bytes of the database file after a TRUNCATE checkpoint (the WAL, if still there, included).
double stored_bytes(const std::string& path) {
  {
    auto database = db::Database::open(path);
    if (!database) fail(database.error().message);
    if (auto status = database->connection().exec("PRAGMA wal_checkpoint(TRUNCATE)"); !status) {
      fail(status.error().message);
    }
  }
  std::error_code ec;
  double bytes = static_cast<double>(std::filesystem::file_size(path, ec));
  const auto wal = path + "-wal";
  if (std::filesystem::exists(wal, ec)) {
    bytes += static_cast<double>(std::filesystem::file_size(wal, ec));
  }
  return bytes;
}

// Seconds to read every sample back through Store::for_each_sample, on a fresh connection.
double export_seconds(const Fixture& f, std::size_t total) {
  auto store = db::Store::open(f.path);
  if (!store) fail(store.error().message);
  std::size_t seen = 0;
  double checksum = 0.0;
  const auto start = Clock::now();
  for (std::int64_t id : f.session_ids) {
    auto status = store->for_each_sample(id, [&](const engine::Sample& s) {
      ++seen;
      checksum += s.hand_position.x();
    });
    if (!status) fail(status.error().message);
  }
  const double seconds = seconds_since(start);
  if (seen != total) fail("exported " + std::to_string(seen) + " of " + std::to_string(total));
  if (checksum == 0.12345) std::printf(" ");  // keeps the reads
  return seconds;
}

// The codec alone, one thread, warm buffers: {encode, decode} samples/s.
std::pair<double, double> codec_rates(const std::vector<std::vector<engine::Sample>>& data,
                                      const std::vector<Row>& rows, std::size_t chunk) {
  std::vector<std::uint8_t> blob;
  std::size_t n = 0;
  auto start = Clock::now();
  for (const auto& d : data) {
    for (std::size_t first = 0; first < d.size(); first += chunk) {
      const auto block = std::span(d).subspan(first, std::min(chunk, d.size() - first));
      db::pack_samples(block, blob);
      n += block.size();
    }
  }
  const double encode = static_cast<double>(n) / seconds_since(start);
  std::vector<engine::Sample> samples;
  samples.reserve(chunk);
  double checksum = 0.0;
  start = Clock::now();
  for (const auto& r : rows) {
    samples.clear();
    if (!db::unpack_samples(r.blob, samples)) fail("a block does not decode");
    checksum += samples.back().t_s;
  }
  const double decode = static_cast<double>(n) / seconds_since(start);
  if (checksum == 0.12345) std::printf(" ");
  return {encode, decode};
}

std::string load_average() {
  std::FILE* f = std::fopen("/proc/loadavg", "r");
  char buffer[64] = {};
  if (f != nullptr) {
    if (std::fgets(buffer, sizeof buffer, f) == nullptr) buffer[0] = 0;
    std::fclose(f);
  }
  std::string text(buffer);
  return text.substr(0, text.find(' ', text.find(' ', text.find(' ') + 1) + 1));
}

}  // namespace

int main(int argc, char** argv) {
  const double seconds_per_session = argc > 1 ? std::atof(argv[1]) : 300.0;
  const auto sessions = static_cast<std::size_t>(argc > 2 ? std::atoi(argv[2]) : 8);
  const auto piece = static_cast<std::size_t>(argc > 3 ? std::atoi(argv[3]) : 50);
  const int reps = argc > 4 ? std::atoi(argv[4]) : 5;
  if (seconds_per_session <= 0 || sessions == 0 || piece == 0 || reps <= 0) {
    fail("usage: ingest_bench [seconds_per_session] [sessions] [piece] [reps]");
  }
  const auto ticks = static_cast<std::size_t>(seconds_per_session * 1000.0);
  const std::size_t simulated = std::min<std::size_t>(ticks, 60'000);
  const std::size_t chunk = db::RecorderConfig{}.samples_per_chunk;

  const db::testing::TempDir temp;  // removed at the end
  if (temp.path().empty()) fail("cannot create a temporary directory");
  const std::filesystem::path& dir = temp.path();

  auto t = Clock::now();
  std::vector<std::vector<engine::Sample>> data;
  for (std::size_t s = 0; s < sessions; ++s) data.push_back(record(ticks, simulated, 11 + s));
  const std::size_t total = ticks * sessions;
  std::printf(
      "# %zu sessions x %zu samples at 1 kHz (%zu simulated each, in %.1f s in all; then "
      "repeated), pump pieces of %zu, blocks of %zu, %d repetitions, files in %s; load %s\n",
      sessions, ticks, simulated, seconds_since(t), piece, chunk, reps, dir.c_str(),
      load_average().c_str());
  const auto rows = make_rows(data, chunk);
  double blob_bytes = 0.0;
  for (const auto& r : rows) blob_bytes += static_cast<double>(r.blob.size());

  std::vector<double> bare_s, bare_cpu, writer_s, writer_cpu, sustained, batch_blocks;
  Fixture last_bare, last_writer;
  for (int r = 0; r < reps; ++r) {
    last_writer = make_database(dir, "writer" + std::to_string(r) + ".db", sessions);
    const Run w = run_writer(last_writer, data, piece, total);
    if (w.blocks != rows.size()) {
      std::printf("#   note: the writer wrote %llu blocks, the bare loop writes %zu\n",
                  static_cast<unsigned long long>(w.blocks), rows.size());
    }
    writer_s.push_back(w.seconds);
    writer_cpu.push_back(w.cpu_seconds);
    sustained.push_back(w.sustained);
    batch_blocks.push_back(w.blocks_per_batch);

    last_bare = make_database(dir, "bare" + std::to_string(r) + ".db", sessions);
    const auto per_tx = static_cast<std::size_t>(std::max(1.0, w.blocks_per_batch + 0.5));
    const Run b = run_bare(last_bare, rows, per_tx);
    bare_s.push_back(b.seconds);
    bare_cpu.push_back(b.cpu_seconds);
    std::printf(
        "#   repetition %d: writer %.3f s (%.3f CPU s, %.0f blocks per transaction), bare %.3f s "
        "(%.3f CPU s); load %s\n",
        r, w.seconds, w.cpu_seconds, w.blocks_per_batch, b.seconds, b.cpu_seconds,
        load_average().c_str());
  }
  const double n = static_cast<double>(total);
  const double bare_rate = n / median(bare_s);
  const double writer_rate = n / median(writer_s);
  std::vector<double> paired;  // writer/bare of each repetition: the two ran a moment apart
  for (int r = 0; r < reps; ++r) paired.push_back(bare_s[r] / writer_s[r]);
  const double writer_bytes = stored_bytes(last_writer.path) / n;
  const double bare_bytes = stored_bytes(last_bare.path) / n;
  const double export_rate = n / export_seconds(last_writer, total);
  const auto [encode_rate, decode_rate] = codec_rates(data, rows, chunk);

  std::printf(
      "\n| | samples/s (median) | ratio to bare | CPU s per M samples | bytes/sample on disk |\n"
      "|---|---|---|---|---|\n");
  std::printf(
      "| bare loop: prepared INSERT of the encoded blocks, %.0f blocks per transaction | %.2f M "
      "| 1 | %.2f | %.1f |\n",
      median(batch_blocks), bare_rate / 1e6, median(bare_cpu) / n * 1e6, bare_bytes);
  std::printf(
      "| **RecordingWriter**, first submit to flush() returned | **%.2f M** | **%.2f** | %.2f | "
      "%.1f |\n",
      writer_rate / 1e6, writer_rate / bare_rate, median(writer_cpu) / n * 1e6, writer_bytes);
  std::printf("| RecordingWriter, from its first commit to its last | %.2f M | %.2f | | |\n",
              median(sustained) / 1e6, median(sustained) / bare_rate);
  std::printf("| export: Store::for_each_sample over every session | %.2f M | | | |\n",
              export_rate / 1e6);
  std::printf(
      "| codec alone, one thread: pack_samples / unpack_samples | %.1f M / %.1f M | | | "
      "%.1f in the BLOBs |\n",
      encode_rate / 1e6, decode_rate / 1e6, blob_bytes / n);
  std::printf(
      "\nwriter/bare %.2f (median of the repetitions' own ratios %.2f; goal >= 0.8), writer %.2f M "
      "samples/s (goal >= 1 M); load %s\n",
      writer_rate / bare_rate, median(paired), writer_rate / 1e6, load_average().c_str());
  return 0;
}
