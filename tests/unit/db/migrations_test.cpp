#include "db/migrations.hpp"

#include <gtest/gtest.h>

#include <set>

#include "db/database.hpp"
#include "tests/unit/db/test_support.hpp"

namespace bead::db {
namespace {

using testing::TempDir;

Connection raw(const std::string& path) {
  auto c = Connection::open(path, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE);
  EXPECT_TRUE(c.ok());
  return std::move(c.value());
}

std::set<std::string> names(Connection& c, const std::string& type) {
  std::set<std::string> out;
  auto stmt =
      c.prepare("SELECT name FROM sqlite_schema WHERE type = ?1 AND name NOT LIKE 'sqlite_%'");
  EXPECT_TRUE(stmt.ok());
  stmt->bind_text(1, type);
  while (*stmt->step()) out.insert(stmt->column_text(0));
  return out;
}

TEST(Migrations, AreNumberedFromOneWithoutGaps) {
  const auto& list = migrations();
  ASSERT_FALSE(list.empty());
  for (std::size_t i = 0; i < list.size(); ++i) {
    EXPECT_EQ(list[i].version, static_cast<int>(i) + 1);
    EXPECT_FALSE(list[i].sql.empty());
    EXPECT_FALSE(list[i].description.empty());
  }
  EXPECT_EQ(latest_schema_version(), list.back().version);
}

TEST(Migrations, FreshFileGetsTheWholeSchema) {
  TempDir dir;
  Connection c = raw(dir.file("m.db"));
  ASSERT_TRUE(c.exec("PRAGMA foreign_keys = ON").ok());
  auto status = apply_migrations(c);
  ASSERT_TRUE(status.ok()) << status.error().message;
  auto version = schema_version(c);
  ASSERT_TRUE(version.ok());
  EXPECT_EQ(*version, latest_schema_version());
  EXPECT_EQ(*c.query_int64("PRAGMA application_id"), kBeadApplicationId);

  const std::set<std::string> tables = {"patients", "plans",     "sessions",
                                        "trials",   "telemetry", "events"};
  EXPECT_EQ(names(c, "table"), tables);
  const auto indexes = names(c, "index");
  for (const char* index : {"plans_by_patient", "sessions_by_patient", "sessions_by_plan",
                            "sessions_by_state", "events_by_session"}) {
    EXPECT_TRUE(indexes.count(index)) << index;
  }
  // Not yet: they come with the security migration.
  for (const char* later : {"users", "auth_tokens", "audit_log"}) {
    EXPECT_FALSE(names(c, "table").count(later)) << later;
  }
}

TEST(Migrations, ApplyingTwiceChangesNothing) {
  TempDir dir;
  Connection c = raw(dir.file("m.db"));
  ASSERT_TRUE(apply_migrations(c).ok());
  const int changes_before = sqlite3_total_changes(c.handle());
  auto again = apply_migrations(c);
  ASSERT_TRUE(again.ok()) << again.error().message;
  EXPECT_EQ(sqlite3_total_changes(c.handle()), changes_before);
  EXPECT_EQ(*schema_version(c), latest_schema_version());
}

TEST(Migrations, EachRunsInItsOwnTransaction) {
  TempDir dir;
  Connection c = raw(dir.file("m.db"));
  const std::vector<Migration> broken = {
      {1, "one", "CREATE TABLE one (x INTEGER)"},
      {2, "two", "CREATE TABLE two (x INTEGER); INSERT INTO two VALUES (2)"},
      {3, "three", "CREATE TABLE three (x INTEGER); INSERT INTO no_such_table VALUES (1)"},
  };
  auto status = apply_migrations(c, broken);
  ASSERT_FALSE(status.ok());
  EXPECT_NE(status.error().message.find("migration 3"), std::string::npos)
      << status.error().message;
  EXPECT_EQ(*schema_version(c), 2);
  EXPECT_EQ(names(c, "table"), (std::set<std::string>{"one", "two"}));  // "three" rolled back
  EXPECT_TRUE(sqlite3_get_autocommit(c.handle()));                      // no transaction left open

  std::vector<Migration> fixed = broken;
  fixed[2].sql = "CREATE TABLE three (x INTEGER)";
  ASSERT_TRUE(apply_migrations(c, fixed).ok());
  EXPECT_EQ(*schema_version(c), 3);
  EXPECT_EQ(*c.query_int64("SELECT count(*) FROM two"), 1);  // migration 2 was not re-run
}

TEST(Migrations, UpgradesAnOlderFile) {
  TempDir dir;
  Connection c = raw(dir.file("m.db"));
  const std::vector<Migration> v1 = {{1, "one", "CREATE TABLE one (x INTEGER)"}};
  ASSERT_TRUE(apply_migrations(c, v1).ok());
  std::vector<Migration> v2 = v1;
  v2.push_back({2, "two", "ALTER TABLE one ADD COLUMN y TEXT"});
  ASSERT_TRUE(apply_migrations(c, v2).ok());
  EXPECT_EQ(*schema_version(c), 2);
  EXPECT_TRUE(c.exec("INSERT INTO one (x, y) VALUES (1, 'a')").ok());
}

TEST(Migrations, NewerFileIsRefused) {
  TempDir dir;
  Connection c = raw(dir.file("m.db"));
  ASSERT_TRUE(c.exec("PRAGMA user_version = 7").ok());
  auto status = apply_migrations(c);
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.error().code, "db_newer_version");
  EXPECT_NE(status.error().message.find("7"), std::string::npos);
  EXPECT_EQ(*schema_version(c), 7);
}

TEST(Migrations, BadNumberingIsRefused) {
  TempDir dir;
  Connection c = raw(dir.file("m.db"));
  const std::vector<Migration> gap = {{1, "one", "CREATE TABLE one (x INTEGER)"},
                                      {3, "three", "CREATE TABLE three (x INTEGER)"}};
  auto status = apply_migrations(c, gap);
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.error().code, "db_error");
  EXPECT_EQ(*schema_version(c), 0);
  EXPECT_TRUE(names(c, "table").empty());
}

TEST(Migrations, SchemaRefusesBadValues) {
  TempDir dir;
  auto db = Database::open(dir.file("bead.db"));
  ASSERT_TRUE(db.ok());
  Connection& c = db->connection();
  ASSERT_TRUE(c.exec("INSERT INTO patients (id, display_name) VALUES (1, 'p')").ok());
  ASSERT_TRUE(c.exec("INSERT INTO plans (id, patient_id, spec_json) VALUES (1, 1, '{}')").ok());
  EXPECT_EQ(
      c.exec("INSERT INTO patients (display_name, affected_side) VALUES ('q', 'up')").error().code,
      "db_constraint");
  EXPECT_EQ(c.exec("INSERT INTO sessions (patient_id, plan_id, pacing, state) "
                   "VALUES (1, 1, 'realtime', 'flying')")
                .error()
                .code,
            "db_constraint");
  EXPECT_EQ(c.exec("INSERT INTO sessions (patient_id, plan_id, pacing) VALUES (1, 1, 'slow')")
                .error()
                .code,
            "db_constraint");
  // STRICT tables refuse values of the wrong type.
  EXPECT_FALSE(c.exec("INSERT INTO patients (display_name, birth_year) VALUES ('r', 'abc')").ok());
  // Defaults: created_at is UTC ISO-8601 with 'Z', state starts as created.
  ASSERT_TRUE(
      c.exec("INSERT INTO sessions (id, patient_id, plan_id, pacing) VALUES (5, 1, 1, 'fast')")
          .ok());
  auto stmt = c.prepare("SELECT state, created_at, deadline_misses FROM sessions WHERE id = 5");
  ASSERT_TRUE(stmt.ok());
  ASSERT_TRUE(*stmt->step());
  EXPECT_EQ(stmt->column_text(0), "created");
  EXPECT_EQ(stmt->column_text(1).size(), 20u);
  EXPECT_EQ(stmt->column_text(1).back(), 'Z');
  EXPECT_EQ(stmt->column_int64(2), 0);
}

// The reads of db/store.cpp and db/recording_writer.cpp use an index, not a table scan or a
// temporary sort.
TEST(Migrations, ReadsUseIndexes) {
  TempDir dir;
  auto db = Database::open(dir.file("bead.db"));
  ASSERT_TRUE(db.ok());
  Connection& c = db->connection();
  const char* queries[] = {
      "SELECT seq, sample_count, data FROM telemetry WHERE session_id = 1 ORDER BY seq",
      "SELECT t0_s, data FROM telemetry WHERE session_id = 1 ORDER BY seq DESC LIMIT 1",
      "SELECT coalesce(max(seq) + 1, 0) FROM telemetry WHERE session_id = 1",
      "SELECT * FROM trials WHERE session_id = 1 ORDER BY idx",
      "SELECT * FROM events WHERE session_id = 1 ORDER BY id",
      "SELECT max(t_s) FROM events WHERE session_id = 1",
      "SELECT * FROM sessions s JOIN plans p ON p.id = s.plan_id WHERE s.patient_id = 1 "
      "ORDER BY s.created_at DESC, s.id DESC",
      "SELECT id FROM sessions WHERE state IN ('running', 'paused')",
      "SELECT count(*) FROM trials t WHERE t.session_id = 1 AND t.completed = 1",
  };
  for (const char* query : queries) {
    auto plan = c.prepare(std::string("EXPLAIN QUERY PLAN ") + query);
    ASSERT_TRUE(plan.ok()) << query << ": " << plan.error().message;
    std::string details;
    while (*plan->step()) details += plan->column_text(3) + "; ";
    EXPECT_EQ(details.find("SCAN "), std::string::npos) << query << " -> " << details;
    EXPECT_EQ(details.find("TEMP B-TREE"), std::string::npos) << query << " -> " << details;
  }
}

}  // namespace
}  // namespace bead::db

namespace bead::db {
namespace {

// A file written by the first schema (passive reaches only) upgrades with its trials kept: a
// finished one reads as reached, one the session ended during as aborted.
TEST(Migrations, SchemaOneTrialsGainTheirOutcome) {
  TempDir dir;
  Connection c = raw(dir.file("v1.db"));
  const std::vector<Migration> v1(migrations().begin(), migrations().begin() + 1);
  ASSERT_TRUE(apply_migrations(c, v1).ok());
  ASSERT_TRUE(c.exec("INSERT INTO patients (display_name) VALUES ('A')").ok());
  ASSERT_TRUE(c.exec("INSERT INTO plans (patient_id, spec_json) VALUES (1, '{}')").ok());
  ASSERT_TRUE(
      c.exec("INSERT INTO sessions (patient_id, plan_id, pacing) VALUES (1, 1, 'fast')").ok());
  for (int i = 0; i < 2; ++i) {
    ASSERT_TRUE(c.exec("INSERT INTO trials VALUES (1, " + std::to_string(i) +
                       ", 0, 0, 0, 0, 0, 0, 0.1, 0, 0, 0.5, 2.5, 1.5, 1.4, 0.001, 0.002, 0.001, "
                       "0.2, " +
                       std::to_string(1 - i) + ", '{}', 0)")
                    .ok());
  }
  ASSERT_TRUE(apply_migrations(c).ok());
  EXPECT_EQ(*schema_version(c), latest_schema_version());
  EXPECT_EQ(*c.query_int64("SELECT count(*) FROM trials WHERE outcome = 'reached' AND idx = 0"), 1);
  EXPECT_EQ(*c.query_int64("SELECT count(*) FROM trials WHERE outcome = 'aborted' AND idx = 1"), 1);
  EXPECT_EQ(*c.query_int64("SELECT count(*) FROM trials WHERE kind = 'point_to_point' AND "
                           "mode = 'passive' AND intended_target = -1"),
            2);
  EXPECT_FALSE(c.exec("UPDATE trials SET outcome = 'won'").ok());
}

}  // namespace
}  // namespace bead::db
