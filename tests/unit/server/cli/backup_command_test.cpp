#include "server/cli/backup_command.hpp"

#include <gtest/gtest.h>
#include <stdlib.h>

#include <filesystem>
#include <fstream>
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

CommandRun run_captured(const BackupOptions& options) {
  return testing::run_captured([&] { return run_backup(options); });
}

void make_database(const std::string& path) {
  auto store = db::Store::open(path);
  ASSERT_TRUE(store.ok());
  ASSERT_TRUE(store
                  ->create_patient(db::NewPatient{"C-1", 1966, "both", "", std::nullopt, "",
                                                  std::nullopt, "unknown"})
                  .ok());
}

TEST(BackupCommand, PrintsAOneLineSummary) {
  Dir dir;
  make_database(dir.file("bead.db"));
  BackupOptions options;
  options.db_path = dir.file("bead.db");
  options.out_path = dir.file("copy.db");
  const CommandRun r = run_captured(options);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err, "");
  ASSERT_FALSE(r.out.empty());
  EXPECT_EQ(r.out.find('\n'), r.out.size() - 1) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["out"], options.out_path);
  EXPECT_GT(j["pages"].get<int>(), 0);
  EXPECT_EQ(j["bytes"].get<std::int64_t>(),
            static_cast<std::int64_t>(fs::file_size(options.out_path)));
  EXPECT_GE(j["seconds"].get<double>(), 0.0);
  EXPECT_EQ(j["schema_version"], db::latest_schema_version());
  EXPECT_EQ(j["integrity"], "ok");
}

TEST(BackupCommand, AnExistingOutNamesTheOptionAndForceReplacesIt) {
  Dir dir;
  make_database(dir.file("bead.db"));
  BackupOptions options;
  options.db_path = dir.file("bead.db");
  options.out_path = dir.file("copy.db");
  { std::ofstream(options.out_path) << "old"; }
  CommandRun r = run_captured(options);
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(r.err.rfind("bead backup: --out: '" + options.out_path + "' already exists", 0), 0u)
      << r.err;
  EXPECT_EQ(fs::file_size(options.out_path), 3u);

  options.force = true;
  r = run_captured(options);
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_GT(fs::file_size(options.out_path), 3u);
}

TEST(BackupCommand, AMissingDatabaseIsAnError) {
  Dir dir;
  BackupOptions options;
  options.db_path = dir.file("absent.db");
  options.out_path = dir.file("copy.db");
  const CommandRun r = run_captured(options);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("absent.db' does not exist"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(options.db_path));
  EXPECT_FALSE(fs::exists(options.out_path));
}

}  // namespace
}  // namespace bead::server
