#include "db/backup.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <thread>
#include <vector>

#include "db/integrity.hpp"
#include "db/migrations.hpp"
#include "db/recording_writer.hpp"
#include "db/store.hpp"
#include "tests/unit/db/test_support.hpp"

namespace bead::db {
namespace {

using engine::Sample;
using testing::file_bytes;
using testing::make_sample;
using testing::same_sample;
using testing::TempDir;
using testing::write_file;

namespace fs = std::filesystem;

std::set<std::string> entries(const fs::path& dir) {
  std::set<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) out.insert(e.path().filename().string());
  return out;
}

// A source database with a patient, a session and `samples` samples, written and closed.
std::int64_t make_source(const std::string& path, std::int64_t samples) {
  auto store = Store::open(path);
  EXPECT_TRUE(store.ok());
  const auto patient = store->create_patient(
      NewPatient{"B-1", 1950, "left", "backup", std::nullopt, "", std::nullopt, "unknown"});
  NewSession n;
  n.patient_id = patient->id;
  n.plan_json = "{}";
  n.pacing = "fast";
  const auto session = store->create_session(n);
  auto writer = RecordingWriter::open(path);
  EXPECT_TRUE(writer.ok());
  std::vector<Sample> batch;
  for (std::int64_t k = 0; k < samples; ++k) batch.push_back(make_sample(k));
  EXPECT_TRUE((*writer)->submit_samples(session->id, batch));
  (*writer)->finish_session(session->id);
  EXPECT_TRUE((*writer)->flush().ok());
  return session->id;
}

std::vector<Sample> samples_of(const std::string& path, std::int64_t session_id) {
  OpenOptions options;
  options.create_if_missing = false;
  auto store = Store::open(path, options);
  EXPECT_TRUE(store.ok()) << (store.ok() ? "" : store.error().message);
  std::vector<Sample> out;
  if (!store) return out;
  EXPECT_TRUE(store->for_each_sample(session_id, [&](const Sample& s) { out.push_back(s); }).ok());
  return out;
}

TEST(Backup, CopiesTheDatabaseAndLeavesTheSourceAsItWas) {
  TempDir dir;
  const auto src = dir.file("bead.db");
  const auto out = dir.file("copy.db");
  const auto session = make_source(src, 2500);
  const auto before = file_bytes(src);
  const auto wal_before = file_bytes(src + "-wal");

  auto summary = backup_database(src, out);
  ASSERT_TRUE(summary.ok()) << summary.error().message;
  EXPECT_GT(summary->pages, 0);
  EXPECT_EQ(summary->bytes, static_cast<std::int64_t>(fs::file_size(out)));
  EXPECT_EQ(summary->bytes % summary->pages, 0);
  EXPECT_EQ(summary->schema_version, latest_schema_version());
  EXPECT_GE(summary->steps, 1);
  EXPECT_GT(summary->seconds, 0.0);

  EXPECT_EQ(file_bytes(src), before);
  EXPECT_EQ(file_bytes(src + "-wal"), wal_before);
  // One self-contained file (rollback journal, no -wal beside it) and no temporary left.
  EXPECT_EQ(entries(dir.path()),
            (std::set<std::string>{"bead.db", "bead.db-wal", "bead.db-shm", "copy.db"}));
  // Patients' records: the copy, like the database, is its owner's only.
  EXPECT_EQ(fs::status(out).permissions() & fs::perms::all,
            fs::perms::owner_read | fs::perms::owner_write);
  EXPECT_EQ(fs::status(src).permissions() & fs::perms::all,
            fs::perms::owner_read | fs::perms::owner_write);
  const auto copy = file_bytes(out);
  ASSERT_GT(copy.size(), 100u);
  EXPECT_EQ(copy[18], 1);  // file format: legacy (rollback journal), not WAL
  EXPECT_EQ(copy[19], 1);

  auto report = check_database_file(out);
  ASSERT_TRUE(report.ok()) << report.error().message;
  EXPECT_TRUE(report->ok());
  const auto got = samples_of(out, session);
  ASSERT_EQ(got.size(), 2500u);
  for (std::int64_t k = 0; k < 2500; ++k)
    ASSERT_TRUE(same_sample(got[static_cast<std::size_t>(k)], make_sample(k))) << k;
  auto store = Store::open(out);
  ASSERT_TRUE(store.ok());
  EXPECT_EQ(store->list_patients()->front().display_name, "B-1");
}

// The server's writer keeps committing during the copy: the copy is the snapshot of the moment
// the backup began (at least everything committed before it, a consistent prefix of the
// recording), the writer is not held up, and the copy is never restarted by its commits.
TEST(Backup, WhileARecordingWriterCommits) {
  TempDir dir;
  const auto src = dir.file("bead.db");
  const auto out = dir.file("copy.db");
  constexpr std::int64_t kPrefill = 200'000;  // 17-27 MB of telemetry: a copy of many steps
  const auto session = make_source(src, kPrefill);

  RecorderConfig config;
  config.batch_interval_ms = 10;
  auto writer = RecordingWriter::open(src, config);
  ASSERT_TRUE(writer.ok());
  std::atomic<bool> stop{false};
  std::atomic<std::int64_t> next{kPrefill};
  std::thread producer([&] {
    while (!stop.load()) {
      std::vector<Sample> batch;
      for (int i = 0; i < 20; ++i) batch.push_back(make_sample(next++));
      EXPECT_TRUE((*writer)->submit_samples(session, batch));
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  ASSERT_TRUE((*writer)->flush().ok());
  const std::uint64_t committed_before = (*writer)->stats().committed_samples;
  const std::uint64_t batches_before = (*writer)->stats().committed_batches;

  BackupOptions options;
  options.pages_per_step = 16;
  options.pause_ms = 3;
  auto summary = backup_database(src, out, options);
  const std::uint64_t batches_during = (*writer)->stats().committed_batches - batches_before;
  stop = true;
  producer.join();
  ASSERT_TRUE(summary.ok()) << summary.error().message;
  (*writer)->finish_session(session);
  ASSERT_TRUE((*writer)->flush().ok());
  EXPECT_EQ((*writer)->stats().failed_batches, 0u);
  EXPECT_GT(summary->steps, 50);
  EXPECT_GT(batches_during, 5u) << "the writer should have committed while the copy ran";

  auto report = check_database_file(out);
  ASSERT_TRUE(report.ok()) << report.error().message;
  EXPECT_TRUE(report->ok()) << report->problems.front();
  const auto got = samples_of(out, session);
  EXPECT_GE(got.size(), kPrefill + committed_before);
  EXPECT_LT(got.size(), static_cast<std::size_t>(next.load()));  // a snapshot, not the end
  for (std::size_t k = 0; k < got.size(); ++k)
    ASSERT_TRUE(same_sample(got[k], make_sample(static_cast<std::int64_t>(k)))) << k;
  EXPECT_EQ(samples_of(src, session).size(), static_cast<std::size_t>(next.load()));
}

TEST(Backup, AnExistingOutIsRefusedUnlessOverwriting) {
  TempDir dir;
  const auto src = dir.file("bead.db");
  const auto out = dir.file("copy.db");
  make_source(src, 10);
  write_file(out, "precious");
  auto refused = backup_database(src, out);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.error().code, "output_exists");
  EXPECT_EQ(refused.error().field, "out");
  EXPECT_NE(refused.error().message.find(out), std::string::npos) << refused.error().message;
  EXPECT_NE(refused.error().message.find("--force"), std::string::npos);
  EXPECT_EQ(file_bytes(out), std::vector<char>({'p', 'r', 'e', 'c', 'i', 'o', 'u', 's'}));

  BackupOptions force;
  force.overwrite = true;
  auto replaced = backup_database(src, out, force);
  ASSERT_TRUE(replaced.ok()) << replaced.error().message;
  EXPECT_TRUE(check_database_file(out)->ok());

  // A -wal beside the destination: it may be open in a server.
  write_file(out + "-wal", "");
  auto in_use = backup_database(src, out, force);
  ASSERT_FALSE(in_use.ok());
  EXPECT_EQ(in_use.error().code, "output_in_use");
  EXPECT_EQ(in_use.error().field, "out");
}

TEST(Backup, TheSourceItselfOrADirectoryIsNoOut) {
  TempDir dir;
  const auto src = dir.file("bead.db");
  make_source(src, 10);
  const auto before = file_bytes(src);
  BackupOptions force;
  force.overwrite = true;
  for (const std::string& out :
       {src, (dir.path() / "." / "bead.db").string(), dir.path().string()}) {
    auto refused = backup_database(src, out, force);
    ASSERT_FALSE(refused.ok()) << out;
    EXPECT_EQ(refused.error().code, "invalid_field") << out;
    EXPECT_EQ(refused.error().field, "out");
  }
  EXPECT_EQ(file_bytes(src), before);

  auto no_dir = backup_database(src, dir.file("no/such/dir/copy.db"));
  ASSERT_FALSE(no_dir.ok());
  EXPECT_EQ(no_dir.error().code, "db_cannot_open");
  EXPECT_EQ(no_dir.error().field, "out");
  EXPECT_NE(no_dir.error().message.find("does not exist"), std::string::npos);
}

TEST(Backup, ASourceThatIsNotABeadDatabaseIsRefusedAndUntouched) {
  TempDir dir;
  const auto out = dir.file("copy.db");
  struct Case {
    std::string name;
    std::string code;
  };
  // Not SQLite.
  write_file(dir.file("text.db"), std::string(4096, 'x'));
  // Another application's database.
  {
    auto c = Connection::open(dir.file("other.db"), SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE);
    ASSERT_TRUE(c->exec("CREATE TABLE t (x INTEGER); PRAGMA application_id = 7").ok());
  }
  // A Bead database of a newer schema.
  {
    make_source(dir.file("newer.db"), 10);
    auto c = Connection::open(dir.file("newer.db"), SQLITE_OPEN_READWRITE);
    ASSERT_TRUE(
        c->exec("PRAGMA user_version = " + std::to_string(latest_schema_version() + 1)).ok());
  }
  // An empty file (a database that never was).
  write_file(dir.file("empty.db"), "");
  const std::vector<Case> cases = {{"text.db", "db_not_a_database"},
                                   {"other.db", "db_not_bead"},
                                   {"newer.db", "db_newer_version"},
                                   {"empty.db", "db_not_bead"},
                                   {"missing.db", "db_cannot_open"}};
  for (const auto& c : cases) {
    const auto src = dir.file(c.name);
    const auto before = file_bytes(src);
    auto refused = backup_database(src, out);
    ASSERT_FALSE(refused.ok()) << c.name;
    EXPECT_EQ(refused.error().code, c.code) << c.name << ": " << refused.error().message;
    EXPECT_NE(refused.error().message.find(src), std::string::npos) << refused.error().message;
    EXPECT_EQ(file_bytes(src), before) << c.name;
    EXPECT_FALSE(fs::exists(out)) << c.name;
  }
  EXPECT_FALSE(fs::exists(dir.file("missing.db")));
  for (const auto& name : entries(dir.path()))
    EXPECT_EQ(name.find(".partial-"), std::string::npos) << name;
}

// Read-only: a source the process cannot write to is backed up all the same.
TEST(Backup, AnUnwritableSourceIsBackedUp) {
  TempDir dir;
  const auto src = dir.file("bead.db");
  const auto session = make_source(src, 300);
  const auto before = file_bytes(src);
  if (!testing::make_unwritable(src, true)) GTEST_SKIP() << "cannot make a file read-only here";
  auto summary = backup_database(src, dir.file("copy.db"));
  testing::make_unwritable(src, false);
  ASSERT_TRUE(summary.ok()) << summary.error().message;
  EXPECT_EQ(file_bytes(src), before);
  EXPECT_EQ(samples_of(dir.file("copy.db"), session).size(), 300u);
}

}  // namespace
}  // namespace bead::db
