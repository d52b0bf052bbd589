#include "server/cli/check_command.hpp"

#include <gtest/gtest.h>
#include <stdlib.h>

#include <filesystem>
#include <string>

#include "db/migrations.hpp"
#include "db/store.hpp"
#include "tests/unit/db/test_support.hpp"
#include "tests/unit/server/command_run.hpp"

namespace bead::server {
namespace {

namespace fs = std::filesystem;

using Dir = db::testing::TempDir;
using testing::CommandRun;

CommandRun run_captured(const std::string& db_path) {
  CheckOptions options;
  options.db_path = db_path;
  return testing::run_captured([&] { return run_check(options); });
}

TEST(CheckCommand, ASoundDatabaseIsOkWithExitStatusZero) {
  Dir dir;
  {
    auto store = db::Store::open(dir.file("bead.db"));
    ASSERT_TRUE(store.ok());
  }
  const CommandRun r = run_captured(dir.file("bead.db"));
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["integrity"], "ok");
  EXPECT_FALSE(j.contains("problems"));
  EXPECT_EQ(j["schema_version"], db::latest_schema_version());
  EXPECT_GT(j["pages"].get<int>(), 0);
  EXPECT_EQ(r.out.find('\n'), r.out.size() - 1);
}

TEST(CheckCommand, ProblemsAreListedWithExitStatusOne) {
  Dir dir;
  {
    auto store = db::Store::open(dir.file("bead.db"));
    ASSERT_TRUE(store.ok());
    auto& c = store->database().connection();
    ASSERT_TRUE(c.exec("PRAGMA foreign_keys = OFF").ok());
    ASSERT_TRUE(c.exec("INSERT INTO plans (patient_id, spec_json) VALUES (42, '{}')").ok());
  }
  const CommandRun r = run_captured(dir.file("bead.db"));
  EXPECT_EQ(r.status, 1);
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["integrity"], "failed");
  ASSERT_EQ(j["problems"].size(), 1u);
  EXPECT_EQ(j["problems"][0], "foreign key: plans rowid 1 refers to a missing patients row");
}

TEST(CheckCommand, AFileThatCannotBeCheckedIsExitStatusTwo) {
  Dir dir;
  const CommandRun r = run_captured(dir.file("absent.db"));
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(r.err.rfind("bead check: ", 0), 0u) << r.err;
  EXPECT_FALSE(fs::exists(dir.file("absent.db")));
}

}  // namespace
}  // namespace bead::server
