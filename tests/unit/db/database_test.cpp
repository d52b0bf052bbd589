#include "db/database.hpp"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "db/migrations.hpp"
#include "tests/unit/db/test_support.hpp"

namespace bead::db {
namespace {

using testing::file_bytes;
using testing::TempDir;
using testing::write_file;

// A raw connection that bypasses Database (to build files Database must refuse).
Connection raw(const std::string& path) {
  auto c = Connection::open(path, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE);
  EXPECT_TRUE(c.ok());
  return std::move(c.value());
}

std::int64_t pragma(Connection& c, const std::string& name) {
  auto v = c.query_int64("PRAGMA " + name);
  EXPECT_TRUE(v.ok()) << name;
  return v.ok() ? *v : -1;
}

TEST(Database, OpenCreatesConfiguresAndMigrates) {
  TempDir dir;
  auto db = Database::open(dir.file("bead.db"));
  ASSERT_TRUE(db.ok()) << db.error().message;
  Connection& c = db->connection();
  auto mode = c.prepare("PRAGMA journal_mode");
  ASSERT_TRUE(mode.ok());
  ASSERT_TRUE(*mode->step());
  EXPECT_EQ(mode->column_text(0), "wal");
  EXPECT_EQ(pragma(c, "synchronous"), 1);  // NORMAL
  EXPECT_EQ(pragma(c, "foreign_keys"), 1);
  EXPECT_EQ(pragma(c, "busy_timeout"), 5000);
  EXPECT_EQ(pragma(c, "user_version"), latest_schema_version());
  EXPECT_EQ(pragma(c, "application_id"), kBeadApplicationId);
  EXPECT_EQ(db->path(), dir.file("bead.db"));
}

TEST(Database, BusyTimeoutIsConfigurable) {
  TempDir dir;
  OpenOptions options;
  options.busy_timeout_ms = 250;
  auto db = Database::open(dir.file("bead.db"), options);
  ASSERT_TRUE(db.ok());
  EXPECT_EQ(pragma(db->connection(), "busy_timeout"), 250);
}

TEST(Database, ReopenKeepsDataAndVersion) {
  TempDir dir;
  const auto path = dir.file("bead.db");
  {
    auto db = Database::open(path);
    ASSERT_TRUE(db.ok());
    ASSERT_TRUE(
        db->connection()
            .exec("INSERT INTO patients (display_name, affected_side) VALUES ('P-1', 'left')")
            .ok());
  }
  auto again = Database::open(path);
  ASSERT_TRUE(again.ok()) << again.error().message;
  EXPECT_EQ(pragma(again->connection(), "user_version"), latest_schema_version());
  auto n = again->connection().query_int64("SELECT count(*) FROM patients");
  ASSERT_TRUE(n.ok());
  EXPECT_EQ(*n, 1);
}

TEST(Database, TwoConnectionsAtOnce) {
  TempDir dir;
  const auto path = dir.file("bead.db");
  auto a = Database::open(path);
  auto b = Database::open(path);
  ASSERT_TRUE(a.ok());
  ASSERT_TRUE(b.ok()) << b.error().message;
  ASSERT_TRUE(a->connection().exec("INSERT INTO patients (display_name) VALUES ('x')").ok());
  auto n = b->connection().query_int64("SELECT count(*) FROM patients");
  ASSERT_TRUE(n.ok());
  EXPECT_EQ(*n, 1);
}

TEST(Database, EmptyFileBecomesADatabase) {
  TempDir dir;
  const auto path = dir.file("empty.db");
  write_file(path, "");
  auto db = Database::open(path);
  ASSERT_TRUE(db.ok()) << db.error().message;
  EXPECT_EQ(pragma(db->connection(), "user_version"), latest_schema_version());
}

void make_newer_database(const std::string& path, bool wal) {
  Connection c = raw(path);
  if (wal) {
    ASSERT_TRUE(c.exec("PRAGMA journal_mode = WAL").ok());
  }
  ASSERT_TRUE(c.exec("CREATE TABLE future_things (x INTEGER)").ok());
  ASSERT_TRUE(c.exec("INSERT INTO future_things VALUES (42)").ok());
  ASSERT_TRUE(c.exec("PRAGMA application_id = " + std::to_string(kBeadApplicationId)).ok());
  ASSERT_TRUE(c.exec("PRAGMA user_version = 99").ok());
}

TEST(Database, NewerVersionIsRefusedAndTheFileUntouched) {
  for (const bool wal : {false, true}) {
    TempDir dir;
    const auto path = dir.file("newer.db");
    make_newer_database(path, wal);
    const auto before = file_bytes(path);
    ASSERT_FALSE(before.empty());

    auto db = Database::open(path);
    ASSERT_FALSE(db.ok()) << "wal=" << wal;
    EXPECT_EQ(db.error().code, "db_newer_version");
    const auto& message = db.error().message;
    EXPECT_NE(message.find("99"), std::string::npos) << message;
    EXPECT_NE(message.find("up to " + std::to_string(latest_schema_version())), std::string::npos)
        << message;
    EXPECT_NE(message.find(path), std::string::npos) << message;

    EXPECT_EQ(file_bytes(path), before) << "wal=" << wal;
    EXPECT_FALSE(std::filesystem::exists(path + "-journal"));
    Connection check = raw(path);
    EXPECT_EQ(pragma(check, "user_version"), 99);
  }
}

TEST(Database, NonSqliteFileIsRefusedAndUnmodified) {
  TempDir dir;
  const auto text = dir.file("notes.txt");
  write_file(text, "patient notes, not a database\n");
  std::string binary(4096, '\0');
  for (std::size_t i = 0; i < binary.size(); ++i)
    binary[i] = static_cast<char>((i * 131 + 7) % 251);
  const auto bin = dir.file("blob.bin");
  write_file(bin, binary);

  for (const auto& path : {text, bin}) {
    const auto before = file_bytes(path);
    auto db = Database::open(path);
    ASSERT_FALSE(db.ok()) << path;
    EXPECT_EQ(db.error().code, "db_not_a_database") << db.error().message;
    EXPECT_NE(db.error().message.find(path), std::string::npos);
    EXPECT_EQ(file_bytes(path), before);
    EXPECT_FALSE(std::filesystem::exists(path + "-wal"));
    EXPECT_FALSE(std::filesystem::exists(path + "-shm"));
    EXPECT_FALSE(std::filesystem::exists(path + "-journal"));
  }
}

TEST(Database, ForeignDatabaseIsRefusedAndUnmodified) {
  TempDir dir;
  const auto path = dir.file("other.db");
  {
    Connection c = raw(path);
    ASSERT_TRUE(c.exec("CREATE TABLE accounts (id INTEGER PRIMARY KEY, name TEXT)").ok());
  }
  const auto before = file_bytes(path);
  auto db = Database::open(path);
  ASSERT_FALSE(db.ok());
  EXPECT_EQ(db.error().code, "db_not_bead") << db.error().message;
  EXPECT_EQ(file_bytes(path), before);
}

TEST(Database, MissingDirectoryIsAClearError) {
  TempDir dir;
  const auto path = (dir.path() / "no" / "such" / "dir" / "bead.db").string();
  auto db = Database::open(path);
  ASSERT_FALSE(db.ok());
  EXPECT_EQ(db.error().code, "db_cannot_open");
  EXPECT_NE(db.error().message.find(path), std::string::npos) << db.error().message;
}

TEST(Database, CreateIfMissingFalseDoesNotCreate) {
  TempDir dir;
  const auto path = dir.file("absent.db");
  OpenOptions options;
  options.create_if_missing = false;
  auto db = Database::open(path, options);
  ASSERT_FALSE(db.ok());
  EXPECT_EQ(db.error().code, "db_cannot_open");
  EXPECT_FALSE(std::filesystem::exists(path));
}

TEST(Database, ReadOnlyFileIsAClearError) {
  TempDir dir;
  const auto path = dir.file("bead.db");
  {
    auto db = Database::open(path);
    ASSERT_TRUE(db.ok());
  }
  // Leave a rollback-journal file so that only the main file matters.
  { ASSERT_TRUE(raw(path).exec("PRAGMA journal_mode = DELETE").ok()); }
  const auto before = file_bytes(path);
  if (!testing::make_unwritable(path, true)) GTEST_SKIP() << "cannot make a file read-only here";
  auto db = Database::open(path);
  testing::make_unwritable(path, false);
  ASSERT_FALSE(db.ok());
  EXPECT_EQ(db.error().code, "db_read_only") << db.error().message;
  EXPECT_NE(db.error().message.find("read-only"), std::string::npos);
  EXPECT_EQ(file_bytes(path), before);
}

// A new database cannot be created in a directory bead may not write to: a clear error naming
// the file and the directory's permissions, and nothing is created there.
TEST(Database, ReadOnlyDirectoryIsAClearError) {
  TempDir dir;
  const auto locked = dir.path() / "locked";
  std::filesystem::create_directory(locked);
  const auto path = (locked / "bead.db").string();
  if (!testing::make_unwritable(locked.string(), true))
    GTEST_SKIP() << "cannot make a directory read-only here";
  // Root ignores permission bits: only the immutable attribute (set above for root) keeps it out.
  {
    const auto probe = (locked / "probe").string();
    const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT, 0600);
    if (fd >= 0) {
      ::close(fd);
      std::filesystem::remove(probe);
      testing::make_unwritable(locked.string(), false);
      GTEST_SKIP() << "this user can write to a read-only directory";
    }
  }
  auto db = Database::open(path);
  const bool empty = std::filesystem::is_empty(locked);
  testing::make_unwritable(locked.string(), false);
  ASSERT_FALSE(db.ok());
  EXPECT_TRUE(db.error().code == "db_cannot_open" || db.error().code == "db_read_only")
      << db.error().code;
  EXPECT_NE(db.error().message.find(path), std::string::npos) << db.error().message;
  EXPECT_NE(db.error().message.find("writable"), std::string::npos) << db.error().message;
  EXPECT_TRUE(empty) << "nothing may be created in the read-only directory";
}

TEST(Database, ForeignKeysAreEnforced) {
  TempDir dir;
  auto db = Database::open(dir.file("bead.db"));
  ASSERT_TRUE(db.ok());
  auto status =
      db->connection().exec("INSERT INTO plans (patient_id, spec_json) VALUES (12345, '{}')");
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.error().code, "db_foreign_key") << status.error().message;
}

}  // namespace
}  // namespace bead::db
