#include "server/cli/user_command.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "db/accounts.hpp"
#include "tests/unit/db/test_support.hpp"
#include "tests/unit/server/command_run.hpp"

namespace bead::server {
namespace {

namespace fs = std::filesystem;

using Dir = db::testing::TempDir;
using testing::CommandRun;

constexpr const char* kPassword = "a long enough password";

CommandRun run(UserAction action, const UserOptions& options, const std::string& input = "") {
  std::istringstream in(input);
  return testing::run_captured([&] { return run_user(action, options, in); });
}

std::vector<nlohmann::json> json_lines(const std::string& out) {
  std::vector<nlohmann::json> lines;
  std::istringstream in(out);
  for (std::string line; std::getline(in, line);) lines.push_back(nlohmann::json::parse(line));
  return lines;
}

class UserCommandTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto made = db::AccountStore::open(db_path());
    ASSERT_TRUE(made.ok()) << made.error().message;
  }

  std::string db_path() const { return dir_.file("bead.db"); }

  UserOptions options(const std::string& username = "", const std::string& role = "") const {
    UserOptions o;
    o.db_path = db_path();
    o.username = username;
    o.role = role;
    o.password_stdin = true;
    return o;
  }

  db::AccountStore store() {
    auto opened = db::AccountStore::open(db_path());
    EXPECT_TRUE(opened.ok());
    return std::move(opened.value());
  }

  Dir dir_;
};

TEST_F(UserCommandTest, AddPrintsTheUserAndStoresThePassword) {
  const CommandRun r =
      run(UserAction::add, options("alice", "therapist"), std::string(kPassword) + "\n");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err, "");
  ASSERT_EQ(r.out.find('\n'), r.out.size() - 1) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_GT(j["id"].get<int>(), 0);
  EXPECT_EQ(j["username"], "alice");
  EXPECT_EQ(j["role"], "therapist");
  EXPECT_EQ(j["disabled"], false);
  EXPECT_EQ(j["created_at"].get<std::string>().size(), 20u);
  EXPECT_EQ(r.out.find("argon2"), std::string::npos);
  EXPECT_EQ(r.out.find(kPassword), std::string::npos);
  // The newline is not part of the password; a CRLF line end neither.
  EXPECT_TRUE(store().verify_password("alice", kPassword).ok());
  ASSERT_EQ(run(UserAction::add, options("bob", "admin"), "windows password\r\n").status, 0);
  EXPECT_TRUE(store().verify_password("bob", "windows password").ok());
  // No line end at all, and only the first line counts.
  ASSERT_EQ(run(UserAction::add, options("carol", "admin"), "no newline here").status, 0);
  EXPECT_TRUE(store().verify_password("carol", "no newline here").ok());
  ASSERT_EQ(run(UserAction::add, options("dave", "admin"), "first line only\nsecond\n").status, 0);
  EXPECT_TRUE(store().verify_password("dave", "first line only").ok());
}

TEST_F(UserCommandTest, ListPrintsOneLinePerUserWithoutHashes) {
  CommandRun r = run(UserAction::list, options());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.out, "");  // no users yet
  ASSERT_EQ(run(UserAction::add, options("alice", "therapist"), kPassword).status, 0);
  ASSERT_EQ(run(UserAction::add, options("root", "admin"), kPassword).status, 0);
  r = run(UserAction::list, options());
  ASSERT_EQ(r.status, 0) << r.err;
  const auto lines = json_lines(r.out);
  ASSERT_EQ(lines.size(), 2u) << r.out;
  EXPECT_EQ(lines[0]["username"], "alice");
  EXPECT_EQ(lines[1]["username"], "root");
  EXPECT_EQ(lines[1]["role"], "admin");
  for (const auto& line : lines) {
    for (const char* key : {"id", "username", "role", "disabled", "created_at"})
      EXPECT_TRUE(line.contains(key)) << key;
    EXPECT_FALSE(line.contains("password_hash"));
  }
  EXPECT_EQ(r.out.find("$argon2"), std::string::npos);
}

TEST_F(UserCommandTest, PasswdChangesThePasswordAndRevokesTokens) {
  ASSERT_EQ(run(UserAction::add, options("alice", "therapist"), kPassword).status, 0);
  auto s = store();
  auto token = s.issue_token(s.get_user("alice")->id);
  ASSERT_TRUE(token.ok());
  const CommandRun r = run(UserAction::passwd, options("alice"), "another long password\n");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["username"], "alice");
  EXPECT_FALSE(s.verify_password("alice", kPassword).ok());
  EXPECT_TRUE(s.verify_password("alice", "another long password").ok());
  EXPECT_FALSE(s.authenticate_token(token->token)->has_value());

  const CommandRun missing = run(UserAction::passwd, options("nobody"), "another long password");
  EXPECT_EQ(missing.status, 2);
  EXPECT_EQ(missing.out, "");
  EXPECT_EQ(missing.err, "bead user passwd: --username: user 'nobody' does not exist\n");
}

TEST_F(UserCommandTest, DisableRefusesFurtherLogins) {
  ASSERT_EQ(run(UserAction::add, options("alice", "therapist"), kPassword).status, 0);
  UserOptions o = options("alice");
  o.password_stdin = false;
  const CommandRun r = run(UserAction::disable, o);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["disabled"], true);
  EXPECT_EQ(store().verify_password("alice", kPassword).error().code, "unauthorized");
  const CommandRun missing = run(UserAction::disable, options("nobody"));
  EXPECT_EQ(missing.status, 2);
  EXPECT_NE(missing.err.find("--username: user 'nobody' does not exist"), std::string::npos);
}

TEST_F(UserCommandTest, BadPasswordsNameTheOption) {
  for (const std::string& input :
       {std::string(), std::string("\n"), std::string("short\n"), std::string(1025, 'x')}) {
    const CommandRun r = run(UserAction::add, options("alice", "therapist"), input);
    EXPECT_EQ(r.status, 2) << input.size();
    EXPECT_EQ(r.out, "");
    EXPECT_EQ(r.err.rfind("bead user add: --password-stdin: ", 0), 0u) << r.err;
  }
  EXPECT_NE(run(UserAction::add, options("alice", "therapist"), "short\n").err.find("12"),
            std::string::npos);
  EXPECT_NE(run(UserAction::passwd, options("alice"), "\n").err.find("empty"), std::string::npos);
  // Without --password-stdin there is no way to give a password.
  UserOptions o = options("alice", "therapist");
  o.password_stdin = false;
  const CommandRun r = run(UserAction::add, o, std::string(kPassword) + "\n");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err.rfind("bead user add: --password-stdin: required", 0), 0u) << r.err;
  EXPECT_EQ(*store().count_users(), 0);
}

TEST_F(UserCommandTest, BadFieldsNameTheOption) {
  CommandRun r = run(UserAction::add, options("Alice", "therapist"), kPassword);
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err.rfind("bead user add: --username: ", 0), 0u) << r.err;
  r = run(UserAction::add, options("alice", "root"), kPassword);
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err.rfind("bead user add: --role: ", 0), 0u) << r.err;
  r = run(UserAction::add, options("", "admin"), kPassword);
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err.rfind("bead user add: --username: ", 0), 0u) << r.err;
  ASSERT_EQ(run(UserAction::add, options("alice", "admin"), kPassword).status, 0);
  r = run(UserAction::add, options("alice", "therapist"), kPassword);
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "bead user add: --username: user 'alice' exists already\n");
}

TEST_F(UserCommandTest, AMissingDatabaseIsRefusedAndNotCreated) {
  for (UserAction action :
       {UserAction::add, UserAction::passwd, UserAction::list, UserAction::disable}) {
    UserOptions o = options("alice", "admin");
    o.db_path = dir_.file("absent.db");
    const CommandRun r = run(action, o, std::string(kPassword) + "\n");
    EXPECT_EQ(r.status, 2);
    EXPECT_EQ(r.out, "");
    EXPECT_NE(r.err.find("--db: '" + o.db_path + "' does not exist"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(o.db_path));
  }
  UserOptions o = options();
  o.db_path = dir_.path().string();  // a directory
  EXPECT_EQ(run(UserAction::list, o).status, 2);
  o.db_path = dir_.file("notes.txt");
  db::testing::write_file(o.db_path, "not a database");
  const CommandRun r = run(UserAction::list, o);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--db: "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("not an SQLite database"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace bead::server
