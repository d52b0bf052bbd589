#include "db/migrations.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "db/database.hpp"
#include "db/integrity.hpp"
#include "db/store.hpp"
#include "db/telemetry_codec.hpp"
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

  const std::set<std::string> tables = {"patients",
                                        "plans",
                                        "sessions",
                                        "trials",
                                        "telemetry",
                                        "events",
                                        "users",
                                        "auth_tokens",
                                        "audit_log",
                                        "clinical_scores",
                                        "reach_calibrations",
                                        "exercise_presets"};
  EXPECT_EQ(names(c, "table"), tables);
  const auto indexes = names(c, "index");
  for (const char* index :
       {"plans_by_patient", "sessions_by_patient", "sessions_by_plan", "sessions_by_state",
        "events_by_session", "auth_tokens_by_user", "audit_log_by_user", "patients_by_owner",
        "telemetry_by_time", "sessions_without_duration", "clinical_scores_by_patient",
        "reach_calibrations_by_patient"}) {
    EXPECT_TRUE(indexes.count(index)) << index;
  }
  EXPECT_EQ(names(c, "trigger"),
            (std::set<std::string>{"audit_log_no_update", "audit_log_no_delete"}));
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
  const int newer = latest_schema_version() + 1;
  ASSERT_TRUE(c.exec("PRAGMA user_version = " + std::to_string(newer)).ok());
  auto status = apply_migrations(c);
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.error().code, "db_newer_version");
  EXPECT_NE(status.error().message.find(std::to_string(newer)), std::string::npos);
  EXPECT_EQ(*schema_version(c), newer);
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
      "SELECT seq FROM telemetry WHERE session_id = 1 AND t0_s <= 2.5 ORDER BY t0_s DESC LIMIT 1",
      "SELECT seq, sample_count, data FROM telemetry WHERE session_id = 1 AND seq BETWEEN 3 AND 7 "
      "ORDER BY seq",
      "SELECT * FROM plans WHERE patient_id = 1 AND name IS NOT NULL ORDER BY id DESC",
      "SELECT 1 FROM plans WHERE id = 3 AND patient_id = 1",
      "UPDATE sessions SET duration_s = 2.5 WHERE plan_id = 3 AND duration_s IS NULL",
      // db/accounts.cpp
      "SELECT * FROM users WHERE username = 'alice'",
      "SELECT * FROM auth_tokens t JOIN users u ON u.id = t.user_id "
      "WHERE t.token_hash = 'ab' AND t.revoked_at IS NULL",
      "UPDATE auth_tokens SET last_used_at = 'x' WHERE token_hash = 'ab' AND revoked_at IS NULL",
      "UPDATE auth_tokens SET revoked_at = 'x' WHERE user_id = 1 AND revoked_at IS NULL",
      "DELETE FROM auth_tokens WHERE user_id = 1 AND created_at <= 'x'",
      "SELECT * FROM audit_log WHERE id < 100 ORDER BY id DESC LIMIT 50",
      "SELECT * FROM patients WHERE owner_id = 1",
      // db/reach_calibrations.cpp, db/exercise_presets.cpp
      "SELECT * FROM reach_calibrations WHERE patient_id = 1 ORDER BY id",
      "SELECT * FROM reach_calibrations WHERE patient_id = 1 ORDER BY id DESC LIMIT 1",
      "SELECT COALESCE(MAX(version), 0) FROM exercise_presets WHERE key = 'user4:reach'",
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

// Store::plans_missing_session_durations reads only the sessions without a duration: the
// partial index holds no others (none at all once the server has filled them in).
TEST(Migrations, SessionsWithoutDurationAreFoundThroughTheirPartialIndex) {
  TempDir dir;
  auto db = Database::open(dir.file("bead.db"));
  ASSERT_TRUE(db.ok());
  auto plan = db->connection().prepare(
      "EXPLAIN QUERY PLAN SELECT id, patient_id, name, spec_json, created_at FROM plans "
      "WHERE id > 0 AND id IN (SELECT plan_id FROM sessions WHERE duration_s IS NULL) "
      "ORDER BY id LIMIT 100");
  ASSERT_TRUE(plan.ok()) << plan.error().message;
  std::vector<std::string> details;
  while (*plan->step()) details.push_back(plan->column_text(3));
  bool uses_index = false;
  for (const auto& d : details) {
    if (d.find("sessions_without_duration") != std::string::npos) uses_index = true;
    if (d.find("SCAN ") != std::string::npos) {
      EXPECT_NE(d.find("USING INDEX sessions_without_duration"), std::string::npos) << d;
    }
    EXPECT_EQ(d.find("TEMP B-TREE"), std::string::npos) << d;
  }
  EXPECT_TRUE(uses_index);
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

// Files written by earlier builds (tests/fixtures/schema_vN.sql, frozen): opened by this build,
// they upgrade to the latest schema with every row kept and readable.
namespace bead::db {
namespace {

std::string fixture_text(const std::string& name) {
  std::ifstream in(std::string(BEAD_FIXTURES) + "/" + name, std::ios::binary);
  EXPECT_TRUE(in.good()) << name;
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// Every row of every table, its columns as SQL literals (quote()), keyed by table; the columns
// are those the table has in `c` (so the rows read before a migration can be read again after
// it, ALTER TABLE ... ADD COLUMN or not).
using TableRows = std::map<std::string, std::vector<std::string>>;
using TableColumns = std::map<std::string, std::vector<std::string>>;

TableColumns columns_of(Connection& c) {
  TableColumns out;
  for (const std::string& table : names(c, "table")) {
    auto info = c.prepare("SELECT name FROM pragma_table_info(?1) ORDER BY cid");
    info->bind_text(1, table);
    while (*info->step()) out[table].push_back(info->column_text(0));
  }
  return out;
}

TableRows rows_of(Connection& c, const TableColumns& columns) {
  TableRows out;
  for (const auto& [table, cols] : columns) {
    std::string select;
    for (const auto& col : cols)
      select += (select.empty() ? "" : " || '|' || ") + ("quote(" + col + ")");
    // In rowid order; a WITHOUT ROWID table (auth_tokens) in primary key order.
    auto rowid = c.prepare("SELECT wr FROM pragma_table_list WHERE schema = 'main' AND name = ?1");
    rowid->bind_text(1, table);
    const bool without_rowid = *rowid->step() && rowid->column_int64(0) == 1;
    auto stmt =
        c.prepare("SELECT " + select + " FROM " + table + (without_rowid ? "" : " ORDER BY rowid"));
    EXPECT_TRUE(stmt.ok()) << table;
    while (*stmt->step()) out[table].push_back(stmt->column_text(0));
  }
  return out;
}

std::vector<engine::Sample> raw_samples(Connection& c) {
  std::vector<engine::Sample> out;
  auto stmt = c.prepare("SELECT data FROM telemetry WHERE session_id = 1 ORDER BY seq");
  while (*stmt->step()) EXPECT_TRUE(unpack_samples(stmt->column_blob(0), out).ok());
  return out;
}

// FNV-1a over every field of every sample (the value the fixture generator printed).
std::uint64_t full_hash(const std::vector<engine::Sample>& samples) {
  std::uint64_t h = 1469598103934665603ull;
  auto mix = [&h](const void* p, std::size_t n) {
    const auto* b = static_cast<const unsigned char*>(p);
    for (std::size_t i = 0; i < n; ++i) h = (h ^ b[i]) * 1099511628211ull;
  };
  for (const engine::Sample& s : samples) {
    mix(&s.t_s, sizeof s.t_s);
    mix(s.hand_position.data(), 3 * sizeof(double));
    mix(s.hand_velocity.data(), 3 * sizeof(double));
    mix(s.interaction_force.data(), 3 * sizeof(double));
    mix(s.bead_position.data(), 3 * sizeof(double));
    mix(s.command_force.data(), 3 * sizeof(double));
    mix(&s.trial_index, sizeof s.trial_index);
    const auto state = static_cast<std::uint8_t>(s.state);
    mix(&state, 1);
    mix(&s.safety_flags, 1);
  }
  return h;
}

// The session all fixtures hold: 304 samples at 100 Hz, 2 trials, 4 state events.
constexpr std::uint64_t kFixtureSampleHash = 0x524dd1e9914c8a3dull;
constexpr std::size_t kFixtureSamples = 304;

struct Loaded {
  TableColumns columns;
  TableRows rows;
  std::vector<engine::Sample> samples;
};

// Loads `fixture` into `path` with a plain connection and reads it all back as stored.
Loaded load_fixture(const std::string& fixture, const std::string& path, int version) {
  Connection c = raw(path);
  auto loaded = c.exec(fixture_text(fixture), "loading " + fixture);
  EXPECT_TRUE(loaded.ok()) << loaded.error().message;
  EXPECT_EQ(*schema_version(c), version);
  EXPECT_EQ(*c.query_int64("PRAGMA application_id"), kBeadApplicationId);
  Loaded out;
  out.columns = columns_of(c);
  out.rows = rows_of(c, out.columns);
  out.samples = raw_samples(c);
  return out;
}

void expect_upgraded_with_every_row(const std::string& fixture, int version) {
  TempDir dir;
  const auto path = dir.file("old.db");
  const Loaded before = load_fixture(fixture, path, version);
  ASSERT_EQ(before.samples.size(), kFixtureSamples);
  ASSERT_EQ(before.rows.at("trials").size(), 2u);

  auto store = Store::open(path);
  ASSERT_TRUE(store.ok()) << store.error().message;
  Connection& c = store->database().connection();
  EXPECT_EQ(*schema_version(c), latest_schema_version());
  // Every row, every column it had, as it was.
  EXPECT_EQ(rows_of(c, before.columns), before.rows);

  // Readable through the Store.
  auto patients = store->list_patients();
  ASSERT_TRUE(patients.ok());
  ASSERT_EQ(patients->size(), 1u);
  const PatientRecord& p = patients->front();
  EXPECT_EQ(p.display_name, "FIXTURE-V" + std::to_string(version) + " Jansen");
  EXPECT_EQ(p.birth_year, 1958);
  EXPECT_EQ(p.affected_side, "left");
  EXPECT_EQ(p.created_at, "2026-01-12T09:30:00Z");

  auto session = store->get_session(1);
  ASSERT_TRUE(session.ok()) << session.error().message;
  EXPECT_EQ(session->state, engine::SessionState::completed);
  EXPECT_EQ(session->pacing, "fast");
  EXPECT_EQ(session->trials_total, 2);
  EXPECT_EQ(session->trials_completed, 2);
  EXPECT_EQ(session->end_t_s, 3.04);
  EXPECT_EQ(session->started_at, "2026-01-12T09:31:05Z");
  const auto plan = nlohmann::json::parse(session->plan_json, nullptr, false);
  ASSERT_TRUE(plan.is_object()) << session->plan_json;
  EXPECT_EQ(plan["exercises"][0]["kind"], "point_to_point");
  EXPECT_EQ(nlohmann::json::parse(session->patient_model_json)["seed"], 7);

  auto trials = store->list_trials(1);
  ASSERT_TRUE(trials.ok()) << trials.error().message;
  ASSERT_EQ(trials->size(), 2u);
  const double starts[] = {0.5, 2.22};
  for (std::size_t i = 0; i < 2; ++i) {
    const TrialRow& row = (*trials)[i];
    const engine::TrialRecord& t = row.trial;
    EXPECT_EQ(t.index, static_cast<int>(i));
    EXPECT_EQ(t.is_return, i == 1);
    EXPECT_DOUBLE_EQ(t.start_s, starts[i]);
    EXPECT_TRUE(t.completed);
    EXPECT_GT(t.peak_speed_m_per_s, 0.1);
    // The values of a passive reach: what migration 2's defaults give schema-1 trials.
    EXPECT_EQ(t.kind, engine::ExerciseKind::point_to_point);
    EXPECT_EQ(t.mode, engine::TherapyMode::passive);
    EXPECT_EQ(t.outcome, engine::TrialOutcome::reached);
    EXPECT_EQ(t.selected_target, 0);
    // Migration 2's default: not known. A schema-2 build knows the one target was meant.
    EXPECT_EQ(t.intended_target, version == 1 ? -1 : 0);
    EXPECT_FALSE(t.robot_initiated);
    EXPECT_EQ(t.initiation_s, 0.0);
    EXPECT_EQ(t.stalls, 0);
    if (version == 1) {
      EXPECT_EQ(t.assist_impulse_ns, 0.0);  // not measured by schema-1 builds
      EXPECT_EQ(row.metrics_json, "{}");
      EXPECT_EQ(row.analysis_version, 0);
    } else {
      EXPECT_GT(t.assist_impulse_ns, 0.0);
      const auto metrics = nlohmann::json::parse(row.metrics_json, nullptr, false);
      ASSERT_TRUE(metrics.is_object()) << row.metrics_json;
      EXPECT_EQ(metrics["analysis_version"], 1);
      EXPECT_GT(metrics["peak_speed_m_per_s"].get<double>(), 0.1);
      EXPECT_EQ(row.analysis_version, 1);
    }
  }

  auto events = store->list_events(1);
  ASSERT_TRUE(events.ok());
  ASSERT_EQ(events->size(), 4u);
  const engine::SessionState states[] = {
      engine::SessionState::running, engine::SessionState::paused, engine::SessionState::running,
      engine::SessionState::completed};
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ((*events)[i].kind, engine::SessionEventKind::state_changed);
    EXPECT_EQ((*events)[i].state, states[i]);
  }
  EXPECT_EQ(events->back().t_s, 3.04);

  std::vector<engine::Sample> samples;
  auto streamed = store->for_each_sample(1, [&](const engine::Sample& s) { samples.push_back(s); });
  ASSERT_TRUE(streamed.ok()) << streamed.error().message;
  ASSERT_EQ(samples.size(), before.samples.size());
  for (std::size_t k = 0; k < samples.size(); ++k)
    ASSERT_TRUE(testing::same_sample(samples[k], before.samples[k])) << "sample " << k;
  EXPECT_EQ(full_hash(samples), kFixtureSampleHash);
  EXPECT_EQ(samples.front().t_s, 0.0);
  EXPECT_DOUBLE_EQ(samples.back().t_s, 3.03);
  EXPECT_TRUE(std::any_of(samples.begin(), samples.end(), [](const engine::Sample& s) {
    return s.state == engine::SessionState::paused;
  }));
  EXPECT_EQ(*store->count_samples(1), static_cast<std::int64_t>(kFixtureSamples));

  auto report = check_integrity(c);
  ASSERT_TRUE(report.ok()) << report.error().message;
  EXPECT_TRUE(report->ok()) << report->problems.front();

  if (version < 3) {
    // The accounts tables are there, empty, and the old patients have no owner (admins only).
    for (const char* table : {"users", "auth_tokens", "audit_log"}) {
      auto n = c.query_int64(std::string("SELECT count(*) FROM ") + table);
      ASSERT_TRUE(n.ok()) << table << ": " << n.error().message;
      EXPECT_EQ(*n, 0) << table;
    }
    EXPECT_EQ(*c.query_int64("SELECT count(*) FROM patients WHERE owner_id IS NULL"), 1);
    EXPECT_EQ(*c.query_int64("SELECT count(*) FROM patients WHERE owner_id IS NOT NULL"), 0);
  } else {
    // The schema-4 fixture: a therapist's account, who owns the patient.
    EXPECT_EQ(*c.query_int64("SELECT count(*) FROM users WHERE username = 'therapist-v4' AND "
                             "role = 'therapist' AND disabled = 0"),
              1);
    EXPECT_EQ(p.owner_id, std::optional<std::int64_t>(1));
  }

  // Sessions from before schema version 5 have no nominal duration: the server fills it in
  // (tests/unit/server/api/session_durations_test.cpp).
  EXPECT_EQ(session->duration_s, std::nullopt);
  EXPECT_EQ(*c.query_int64("SELECT count(*) FROM sessions WHERE duration_s IS NOT NULL"), 0);

  // The upgraded file takes new rows like a new one.
  EXPECT_TRUE(store
                  ->create_patient(NewPatient{"after the upgrade", std::nullopt, "right", "",
                                              std::nullopt, "", std::nullopt, "unknown"})
                  .ok());
  EXPECT_TRUE(c.exec("INSERT INTO users (username, role, password_hash) "
                     "VALUES ('alice', 'therapist', '$argon2id$v=19$...')")
                  .ok());
  EXPECT_TRUE(
      c.exec("UPDATE patients SET owner_id = 1 WHERE display_name = 'after the upgrade'").ok());
}

TEST(Migrations, ASchemaOneFileUpgradesWithEveryRow) {
  expect_upgraded_with_every_row("schema_v1.sql", 1);
}

TEST(Migrations, ASchemaTwoFileUpgradesWithEveryRow) {
  expect_upgraded_with_every_row("schema_v2.sql", 2);
}

TEST(Migrations, ASchemaFourFileUpgradesWithEveryRow) {
  expect_upgraded_with_every_row("schema_v4.sql", 4);
}

// The sessions of a saved plan in a schema-4 file keep it, and have no duration yet either.
TEST(Migrations, ASchemaFourFileKeepsItsSavedPlanAndItsSessions) {
  TempDir dir;
  const auto path = dir.file("v4.db");
  {
    Connection c = raw(path);
    ASSERT_TRUE(c.exec(fixture_text("schema_v4.sql")).ok());
  }
  auto store = Store::open(path);
  ASSERT_TRUE(store.ok()) << store.error().message;
  auto sessions = store->list_sessions_for_patient(1);
  ASSERT_TRUE(sessions.ok()) << sessions.error().message;
  ASSERT_EQ(sessions->size(), 3u);
  for (const SessionRecord& s : *sessions) {
    EXPECT_EQ(s.duration_s, std::nullopt) << "session " << s.id;
    EXPECT_EQ(s.plan_name,
              s.id == 1 ? std::nullopt : std::optional<std::string>("Reaching, week 3"));
    EXPECT_EQ(s.trials_total, s.id == 1 ? 2 : 8);
    // Who ran it and for how long were not kept then: unknown, not zero.
    EXPECT_EQ(s.created_by, std::nullopt);
    EXPECT_EQ(s.active_s, std::nullopt);
    EXPECT_EQ(s.notes, "");
  }
  auto patient = store->get_patient(1);
  ASSERT_TRUE(patient.ok()) << patient.error().message;
  EXPECT_EQ(patient->diagnosis, "");
  EXPECT_EQ(patient->onset_date, std::nullopt);
  EXPECT_EQ(patient->dominant_hand, "unknown");
  auto scores = store->list_clinical_scores(1);
  ASSERT_TRUE(scores.ok()) << scores.error().message;
  EXPECT_TRUE(scores->empty());
  auto missing = store->plans_missing_session_durations(0, 100);
  ASSERT_TRUE(missing.ok()) << missing.error().message;
  ASSERT_EQ(missing->size(), 2u);
  EXPECT_EQ((*missing)[0].id, 1);
  EXPECT_EQ((*missing)[1].id, 2);
  EXPECT_EQ((*missing)[1].name, std::optional<std::string>("Reaching, week 3"));
}

// The schema versions that have a fixture (tests/fixtures/schema_vN.sql).
constexpr int kFixtureVersions[] = {1, 2, 4};

// The fixtures are what their version's migrations make: the same tables, columns and indexes.
TEST(Migrations, FixturesHaveTheirVersionsSchema) {
  for (int version : kFixtureVersions) {
    TempDir dir;
    Connection fixture = raw(dir.file("fixture.db"));
    ASSERT_TRUE(fixture.exec(fixture_text("schema_v" + std::to_string(version) + ".sql")).ok());
    Connection made = raw(dir.file("made.db"));
    const std::vector<Migration> list(migrations().begin(), migrations().begin() + version);
    ASSERT_TRUE(apply_migrations(made, list).ok());
    const char* schema =
        "SELECT type || ' ' || name || ': ' || coalesce(sql, '') FROM sqlite_schema "
        "ORDER BY type, name";
    auto schema_of = [&](Connection& c) {
      std::vector<std::string> out;
      auto stmt = c.prepare(schema);
      while (*stmt->step()) out.push_back(stmt->column_text(0));
      return out;
    };
    EXPECT_EQ(schema_of(fixture), schema_of(made)) << "version " << version;
    EXPECT_EQ(*schema_version(fixture), version);
  }
}

std::vector<std::string> schema_of(Connection& c) {
  std::vector<std::string> out;
  auto stmt = c.prepare(
      "SELECT type || ' ' || name || ': ' || coalesce(sql, '') FROM sqlite_schema "
      "ORDER BY type, name");
  while (*stmt->step()) out.push_back(stmt->column_text(0));
  return out;
}

// An upgraded file has exactly the schema of a new one (the latest version has no fixture of
// its own: a new file is its reference).
TEST(Migrations, UpgradedFixturesHaveTheLatestSchema) {
  TempDir dir;
  Connection made = raw(dir.file("made.db"));
  ASSERT_TRUE(apply_migrations(made).ok());
  const auto latest = schema_of(made);
  for (int version : kFixtureVersions) {
    const std::string path = dir.file("v" + std::to_string(version) + ".db");
    {
      Connection fixture = raw(path);
      ASSERT_TRUE(fixture.exec(fixture_text("schema_v" + std::to_string(version) + ".sql")).ok());
    }
    auto upgraded = Database::open(path);
    ASSERT_TRUE(upgraded.ok()) << upgraded.error().message;
    EXPECT_EQ(schema_of(upgraded->connection()), latest) << "from version " << version;
    EXPECT_EQ(*schema_version(upgraded->connection()), latest_schema_version());
  }
}

}  // namespace
}  // namespace bead::db
