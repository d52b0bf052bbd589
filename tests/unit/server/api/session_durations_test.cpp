// Sessions stored before schema version 5 have no nominal duration on their row; the server
// gives them their plan's when it opens the database, each plan laid out once.
#include "server/api/session_durations.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "engine/therapy/movement_schedule.hpp"
#include "server/api/exercise_library.hpp"
#include "server/http/log.hpp"
#include "tests/unit/db/test_support.hpp"
#include "tests/unit/server/api/open_services.hpp"

namespace bead::server {
namespace {

using nlohmann::json;

const Principal kAdmin{"admin", "admin", 0, ""};

std::uint64_t expansions() {
  return engine::MovementSchedule::expansions();
}

// A file as a schema-4 build left it (tests/fixtures/schema_v4.sql): 3 sessions of 2 plans,
// none with a duration.
std::string schema_four_file(db::testing::TempDir& dir) {
  std::ifstream in(std::string(BEAD_FIXTURES) + "/schema_v4.sql", std::ios::binary);
  EXPECT_TRUE(in.good());
  std::ostringstream sql;
  sql << in.rdbuf();
  const std::string path = dir.file("v4.db");
  auto c = db::Connection::open(path, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE);
  EXPECT_TRUE(c.ok());
  auto loaded = c->exec(sql.str());
  EXPECT_TRUE(loaded.ok()) << loaded.error().message;
  return path;
}

class SessionDurations : public ::testing::Test {
 protected:
  void SetUp() override { set_log_stream(log_ = std::tmpfile()); }
  void TearDown() override {
    set_log_stream(nullptr);
    std::fclose(log_);
  }
  std::string log_text() {
    std::fflush(log_);
    std::rewind(log_);
    std::string text;
    char buffer[4096];
    for (std::size_t n; (n = std::fread(buffer, 1, sizeof buffer, log_)) > 0;)
      text.append(buffer, n);
    return text;
  }
  std::FILE* log_ = nullptr;
};

TEST_F(SessionDurations, ASchemaFourFileGetsThemWhenTheServerOpensIt) {
  db::testing::TempDir dir;
  const std::string path = schema_four_file(dir);
  {
    const auto before = expansions();
    auto service = testing::open_services(path);
    ASSERT_TRUE(service);
    // Each of the two plans once, and each shipped preset once as it is stored.
    const auto shipped = nlohmann::json::parse(shipped_presets_text()).at("presets").size();
    EXPECT_EQ(expansions() - before, 2u + shipped) << "each of the two plans is laid out once";
    EXPECT_NE(log_text().find("event=session_durations_filled sessions=3 plans=2 plans_refused=0"),
              std::string::npos)
        << log_text();

    const auto listed = expansions();
    auto list = service->sessions->list_patient_sessions(1);
    ASSERT_TRUE(list.ok()) << list.error().message;
    EXPECT_EQ(expansions(), listed) << "a list lays out no plan";
    const auto& sessions = list->at("sessions");
    ASSERT_EQ(sessions.size(), 3u);
    for (const json& s : sessions) {
      // Session 1: one reach and its return, each 0.5 s rest + 0.8 s; the saved demo plan:
      // 8 × (0.5 + 1.5) s.
      const double expected = s.at("id") == 1 ? 2.6 : 16.0;
      EXPECT_DOUBLE_EQ(s.at("duration_s").get<double>(), expected) << s.dump();
      EXPECT_FALSE(s.contains("movements"));
    }
    // The same as a session's read, which lays its plan out (loaded at the backfill).
    auto one = service->sessions->get_session(1);
    ASSERT_TRUE(one.ok()) << one.error().message;
    EXPECT_DOUBLE_EQ(one->at("duration_s").get<double>(), 2.6);
    EXPECT_EQ(one->at("movements").size(), 2u);
    EXPECT_EQ(expansions(), listed);
  }
  // Once: the next start finds nothing to do.
  const auto before = expansions();
  auto again = testing::open_services(path);
  ASSERT_TRUE(again);
  EXPECT_EQ(expansions(), before);
  auto store = db::Store::open(path);
  ASSERT_TRUE(store.ok());
  EXPECT_TRUE(store->plans_missing_session_durations(0, 100)->empty());
}

// A plan this build refuses leaves its sessions without a duration (a list shows null), and
// does not stop the others'.
TEST_F(SessionDurations, APlanThisBuildRefusesKeepsNone) {
  db::testing::TempDir dir;
  const std::string path = schema_four_file(dir);
  auto store = db::Store::open(path);
  ASSERT_TRUE(store.ok()) << store.error().message;
  ASSERT_TRUE(store->database()
                  .connection()
                  .exec("UPDATE plans SET spec_json = '{\"exercises\": []}' "
                        "WHERE id = 2")
                  .ok());
  PlanCache plans(engine::RobotConfig{});
  auto filled = backfill_session_durations(*store, plans);
  ASSERT_TRUE(filled.ok()) << filled.error().message;
  EXPECT_EQ(filled->sessions, 1);
  EXPECT_EQ(filled->plans, 1);
  EXPECT_EQ(filled->refused, 1);
  EXPECT_NE(log_text().find("level=warn event=session_durations_filled sessions=1 plans=1 "
                            "plans_refused=1"),
            std::string::npos)
      << log_text();
  EXPECT_DOUBLE_EQ(store->get_session(1)->duration_s.value_or(-1.0), 2.6);
  EXPECT_EQ(store->get_session(2)->duration_s, std::nullopt);

  auto service = testing::open_services(path);  // tried again, refused again
  ASSERT_TRUE(service);
  auto list = service->sessions->list_patient_sessions(1);
  ASSERT_TRUE(list.ok()) << list.error().message;
  for (const json& s : list->at("sessions")) {
    if (s.at("id") == 1) {
      EXPECT_DOUBLE_EQ(s.at("duration_s").get<double>(), 2.6);
    } else {
      EXPECT_TRUE(s.at("duration_s").is_null()) << s.dump();
    }
  }
  // A session's read: no movements, and no duration to show (as before this version).
  auto refused = service->sessions->get_session(2);
  ASSERT_TRUE(refused.ok()) << refused.error().message;
  EXPECT_EQ(refused->at("duration_s"), 0.0);
  EXPECT_TRUE(refused->at("movements").empty());
}

// Many plans: paged, every session filled in.
TEST_F(SessionDurations, EveryPageOfPlansIsFilledIn) {
  db::testing::TempDir dir;
  const std::string path = dir.file("bead.db");
  auto store = db::Store::open(path);
  ASSERT_TRUE(store.ok());
  const auto patient = store->create_patient(
      db::NewPatient{"P", std::nullopt, "left", "", {}, "", std::nullopt, "unknown"});
  ASSERT_TRUE(patient.ok());
  const std::string plan =
      R"({"exercises": [{"kind": "point_to_point", "targets": [[0.1, 0, 0]], "rest_s": 0,)"
      R"( "duration_s": 1.0}]})";
  for (int i = 0; i < 250; ++i) {
    db::NewSession n;
    n.patient_id = patient->id;
    n.plan_json = plan;
    n.pacing = "fast";
    ASSERT_TRUE(store->create_session(n).ok());
  }
  PlanCache plans(engine::RobotConfig{});
  auto filled = backfill_session_durations(*store, plans);
  ASSERT_TRUE(filled.ok()) << filled.error().message;
  EXPECT_EQ(filled->sessions, 250);
  EXPECT_EQ(filled->plans, 250);
  EXPECT_EQ(filled->refused, 0);
  EXPECT_EQ(*store->database().connection().query_int64(
                "SELECT count(*) FROM sessions WHERE duration_s = 1.0"),
            250);
  auto nothing = backfill_session_durations(*store, plans);
  ASSERT_TRUE(nothing.ok());
  EXPECT_EQ(nothing->sessions, 0);
  EXPECT_EQ(nothing->plans, 0);
}

}  // namespace
}  // namespace bead::server
