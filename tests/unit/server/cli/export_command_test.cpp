#include "server/cli/export_command.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "db/store.hpp"
#include "tests/unit/db/test_support.hpp"
#include "tests/unit/server/command_run.hpp"

namespace bead::server {
namespace {

using Dir = db::testing::TempDir;
using nlohmann::json;
using testing::CommandRun;

// A session whose plan waits for a 10 N push (active-assisted): a device whose force cap is
// at or below that cannot run it.
std::int64_t stored_session(const std::string& db_path) {
  auto store = db::Store::open(db_path);
  EXPECT_TRUE(store.ok());
  auto patient = store->create_patient(
      db::NewPatient{"P", std::nullopt, "left", "", {}, "", std::nullopt, "unknown"});
  EXPECT_TRUE(patient.ok());
  db::NewSession s;
  s.patient_id = patient->id;
  s.plan_json = json{{"exercises", json::array({{{"kind", "point_to_point"},
                                                 {"mode", "active_assisted"},
                                                 {"targets", json::array({{0.1, 0.0, 0.0}})},
                                                 {"force_threshold_n", 10.0}}})}}
                    .dump();
  s.pacing = "fast";
  s.trials_total = 1;
  s.duration_s = 2.5;
  auto created = store->create_session(s);
  EXPECT_TRUE(created.ok()) << created.error().message;
  return created->id;
}

std::string write_file(const Dir& dir, const std::string& name, const std::string& text) {
  const std::string path = dir.file(name);
  std::ofstream(path) << text;
  return path;
}

CommandRun run(const ExportOptions& options) {
  return testing::run_captured([&] { return run_export(options); });
}

ExportOptions options_for(const std::string& db_path, std::int64_t session_id) {
  ExportOptions o;
  o.db_path = db_path;
  o.session_id = session_id;
  return o;
}

TEST(ExportCommand, LaysThePlanOutForTheDeviceFile) {
  Dir dir;
  const std::string db_path = dir.file("bead.db");
  const std::int64_t id = stored_session(db_path);

  // The default device (100 N): the plan's one movement.
  CommandRun r = run(options_for(db_path, id));
  ASSERT_EQ(r.status, 0) << r.err;
  json doc = json::parse(r.out);
  EXPECT_EQ(doc["session"]["movements"].size(), 1u);

  // A device capped at 8 N: the plan's 10 N initiation is refused for it, so the export lays
  // out no movements (as the server with that device shows the session).
  ExportOptions o = options_for(db_path, id);
  o.device_path =
      write_file(dir, "weak.json", R"({"force_cap_n": 8, "arm": {"breakaway_force_n": 5}})");
  r = run(o);
  ASSERT_EQ(r.status, 0) << r.err;
  doc = json::parse(r.out);
  EXPECT_TRUE(doc["session"]["movements"].empty()) << doc["session"].dump();
  EXPECT_DOUBLE_EQ(doc["session"]["duration_s"].get<double>(), 2.5);  // as its row keeps it
}

TEST(ExportCommand, ABadDeviceFileIsAnErrorNamingTheField) {
  Dir dir;
  const std::string db_path = dir.file("bead.db");
  const std::int64_t id = stored_session(db_path);
  ExportOptions o = options_for(db_path, id);
  o.out_path = dir.file("out.json");
  o.device_path = write_file(dir, "bad.json", R"({"force_cap_n": 500})");
  CommandRun r = run(o);
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err.rfind("bead export: device.force_cap_n", 0), 0u) << r.err;
  EXPECT_TRUE(r.out.empty());
  EXPECT_FALSE(std::filesystem::exists(o.out_path));

  o.device_path = write_file(dir, "unknown.json", R"({"arm": {"wings": 2}})");
  r = run(o);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("device.arm.wings"), std::string::npos) << r.err;

  o.device_path = dir.file("missing.json");
  r = run(o);
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err.rfind("bead export: ", 0), 0u) << r.err;
  EXPECT_NE(r.err.find("missing.json"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(o.out_path));
}

}  // namespace
}  // namespace bead::server
