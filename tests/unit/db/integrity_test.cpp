#include "db/integrity.hpp"

#include <gtest/gtest.h>

#include <fstream>

#include "db/database.hpp"
#include "db/migrations.hpp"
#include "db/store.hpp"
#include "tests/unit/db/test_support.hpp"

namespace bead::db {
namespace {

using testing::file_bytes;
using testing::TempDir;
using testing::write_file;

// A closed database with a patient and `events` events of one session, in rollback-journal
// mode (everything in the main file, so its bytes can be damaged on purpose).
void make_database(const std::string& path, int events) {
  {
    auto store = Store::open(path);
    ASSERT_TRUE(store.ok());
    const auto patient = store->create_patient(
        NewPatient{"I-1", 1970, "right", "", std::nullopt, "", std::nullopt, "unknown"});
    NewSession n;
    n.patient_id = patient->id;
    n.plan_json = "{}";
    n.pacing = "fast";
    ASSERT_TRUE(store->create_session(n).ok());
    auto& c = store->database().connection();
    ASSERT_TRUE(c.exec("WITH RECURSIVE k(i) AS (SELECT 1 UNION ALL SELECT i + 1 FROM k WHERE i < " +
                       std::to_string(events) +
                       ") INSERT INTO events (session_id, t_s, kind, value) "
                       "SELECT 1, i * 0.001, 'force_clamped', i FROM k")
                    .ok());
  }
  auto c = Connection::open(path, SQLITE_OPEN_READWRITE);
  ASSERT_TRUE(c->exec("PRAGMA journal_mode = DELETE").ok());
}

TEST(Integrity, ASoundDatabaseIsOk) {
  TempDir dir;
  const auto path = dir.file("bead.db");
  make_database(path, 100);
  const auto before = file_bytes(path);
  auto report = check_database_file(path);
  ASSERT_TRUE(report.ok()) << report.error().message;
  EXPECT_TRUE(report->ok()) << report->problems.front();
  EXPECT_EQ(report->schema_version, latest_schema_version());
  EXPECT_GT(report->pages, 1);
  EXPECT_EQ(report->page_size * report->pages, static_cast<std::int64_t>(before.size()));
  EXPECT_EQ(file_bytes(path), before);  // read-only
}

TEST(Integrity, WorksWhileAStoreHasTheFileOpen) {
  TempDir dir;
  const auto path = dir.file("bead.db");
  auto store = Store::open(path);
  ASSERT_TRUE(store.ok());
  ASSERT_TRUE(store
                  ->create_patient(NewPatient{"I-2", std::nullopt, "unknown", "", std::nullopt, "",
                                              std::nullopt, "unknown"})
                  .ok());
  auto report = check_database_file(path);
  ASSERT_TRUE(report.ok()) << report.error().message;
  EXPECT_TRUE(report->ok());
  // And the store can go on writing.
  EXPECT_TRUE(store
                  ->create_patient(NewPatient{"I-3", std::nullopt, "unknown", "", std::nullopt, "",
                                              std::nullopt, "unknown"})
                  .ok());
}

TEST(Integrity, AForeignKeyViolationIsAProblem) {
  TempDir dir;
  const auto path = dir.file("bead.db");
  make_database(path, 3);
  {
    auto c = Connection::open(path, SQLITE_OPEN_READWRITE);
    ASSERT_TRUE(c->exec("PRAGMA foreign_keys = OFF").ok());
    ASSERT_TRUE(c->exec("INSERT INTO events (session_id, t_s, kind) VALUES (99, 0, 'stall')").ok());
  }
  auto report = check_database_file(path);
  ASSERT_TRUE(report.ok()) << report.error().message;
  ASSERT_EQ(report->problems.size(), 1u);
  EXPECT_EQ(report->problems[0], "foreign key: events rowid 4 refers to a missing sessions row");
}

// Damage to an index page: integrity_check names it (or the read stops as corrupt); either way
// a report with problems, not an error.
TEST(Integrity, ADamagedPageIsAProblem) {
  TempDir dir;
  const auto path = dir.file("bead.db");
  make_database(path, 3000);
  std::int64_t root = 0;
  std::int64_t page_size = 0;
  {
    auto c = Connection::open(path, SQLITE_OPEN_READONLY);
    root = *c->query_int64("SELECT rootpage FROM sqlite_schema WHERE name = 'events_by_session'");
    page_size = *c->query_int64("PRAGMA page_size");
  }
  ASSERT_GT(root, 1);
  {
    std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
    // The end of the index's root page: cell content (keys), overwritten with other bytes.
    f.seekp((root * page_size) - 64);
    const std::string garbage(64, '\x7f');
    f.write(garbage.data(), static_cast<std::streamsize>(garbage.size()));
  }
  auto report = check_database_file(path);
  ASSERT_TRUE(report.ok()) << report.error().message;
  EXPECT_FALSE(report->ok());
}

TEST(Integrity, WhatIsNotABeadDatabaseIsAnError) {
  TempDir dir;
  write_file(dir.file("text.db"), std::string(4096, 'x'));
  write_file(dir.file("empty.db"), "");
  {
    auto c = Connection::open(dir.file("other.db"), SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE);
    ASSERT_TRUE(c->exec("CREATE TABLE t (x INTEGER)").ok());
  }
  const std::pair<const char*, const char*> cases[] = {{"text.db", "db_not_a_database"},
                                                       {"empty.db", "db_not_bead"},
                                                       {"other.db", "db_not_bead"},
                                                       {"missing.db", "db_cannot_open"}};
  for (const auto& [name, code] : cases) {
    const auto path = dir.file(name);
    const auto before = file_bytes(path);
    auto report = check_database_file(path);
    ASSERT_FALSE(report.ok()) << name;
    EXPECT_EQ(report.error().code, code) << name << ": " << report.error().message;
    EXPECT_NE(report.error().message.find(path), std::string::npos) << report.error().message;
    EXPECT_EQ(file_bytes(path), before) << name;
  }
  EXPECT_FALSE(std::filesystem::exists(dir.file("missing.db")));
}

}  // namespace
}  // namespace bead::db
