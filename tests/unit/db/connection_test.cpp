#include "db/connection.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include "db/transaction.hpp"
#include "test_support.hpp"

namespace bead::db {
namespace {

Connection memory() {
  auto c = Connection::open(":memory:", SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE);
  EXPECT_TRUE(c.ok());
  return std::move(c.value());
}

TEST(Connection, ErrorsCarryCodesAndContext) {
  Connection c = memory();
  ASSERT_TRUE(c.exec("PRAGMA foreign_keys = ON").ok());
  ASSERT_TRUE(c.exec("CREATE TABLE p (id INTEGER PRIMARY KEY);"
                     "CREATE TABLE k (p INTEGER REFERENCES p (id), v TEXT NOT NULL UNIQUE)")
                  .ok());
  auto fk = c.exec("INSERT INTO k VALUES (7, 'a')", "inserting k");
  ASSERT_FALSE(fk.ok());
  EXPECT_EQ(fk.error().code, "db_foreign_key");
  EXPECT_EQ(fk.error().message, "inserting k: FOREIGN KEY constraint failed");
  auto not_null = c.exec("INSERT INTO k VALUES (NULL, NULL)");
  EXPECT_EQ(not_null.error().code, "db_constraint");
  auto syntax = c.prepare("SELEC 1");
  ASSERT_FALSE(syntax.ok());
  EXPECT_EQ(syntax.error().code, "db_error");
  EXPECT_NE(syntax.error().message.find("SELEC 1"), std::string::npos);
}

unsigned mode_of(const std::string& path) {
  struct stat st {};
  EXPECT_EQ(stat(path.c_str(), &st), 0) << path;
  return st.st_mode & 0777u;
}

TEST(Connection, ANewDatabaseFileAndItsWalAreReadableByTheOwnerOnly) {
  testing::TempDir dir;
  const std::string path = dir.file("new.db");
  {
    auto c = Connection::open(path, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE);
    ASSERT_TRUE(c.ok()) << c.error().message;
    ASSERT_TRUE(c->exec("PRAGMA journal_mode = WAL; CREATE TABLE t (v INTEGER);"
                        "INSERT INTO t VALUES (1)")
                    .ok());
    EXPECT_EQ(mode_of(path), 0600u);
    EXPECT_EQ(mode_of(path + "-wal"), 0600u);
    EXPECT_EQ(mode_of(path + "-shm"), 0600u);
  }
  // An existing file keeps its mode (the operator's choice), and its data.
  ASSERT_EQ(chmod(path.c_str(), 0640), 0);
  auto again = Connection::open(path, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE);
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(mode_of(path), 0640u);
  auto v = again->query_int64("SELECT v FROM t");
  ASSERT_TRUE(v.ok());
  EXPECT_EQ(v.value(), 1);
}

TEST(Connection, StatementBindsAndReads) {
  Connection c = memory();
  ASSERT_TRUE(c.exec("CREATE TABLE t (i INTEGER, d REAL, s TEXT, b BLOB, n TEXT)").ok());
  auto insert = c.prepare("INSERT INTO t VALUES (?1, ?2, ?3, ?4, ?5)");
  ASSERT_TRUE(insert.ok());
  const std::vector<std::uint8_t> bytes = {0, 1, 2, 255};
  insert->bind_int64(1, -5'000'000'000);
  insert->bind_double(2, 0.1);
  insert->bind_text(3, std::string_view("h\0i", 3));
  insert->bind_blob(4, bytes);
  insert->bind_optional_text(5, std::nullopt);
  ASSERT_TRUE(insert->run().ok());
  EXPECT_EQ(c.changes(), 1);
  EXPECT_EQ(c.last_insert_rowid(), 1);

  auto select = c.prepare("SELECT i, d, s, b, n FROM t");
  ASSERT_TRUE(select.ok());
  ASSERT_TRUE(*select->step());
  EXPECT_EQ(select->column_int64(0), -5'000'000'000);
  EXPECT_EQ(select->column_double(1), 0.1);
  EXPECT_EQ(select->column_text(2), std::string("h\0i", 3));
  const auto blob = select->column_blob(3);
  EXPECT_EQ(std::vector<std::uint8_t>(blob.begin(), blob.end()), bytes);
  EXPECT_TRUE(select->column_is_null(4));
  EXPECT_FALSE(select->column_optional_text(4).has_value());
  EXPECT_FALSE(*select->step());
}

TEST(Connection, BindErrorIsReportedByStep) {
  Connection c = memory();
  auto stmt = c.prepare("SELECT ?1");
  ASSERT_TRUE(stmt.ok());
  stmt->bind_int64(5, 1);  // no such parameter
  auto row = stmt->step();
  ASSERT_FALSE(row.ok());
  EXPECT_NE(row.error().message.find("parameter 5"), std::string::npos) << row.error().message;
  stmt->reset();
  stmt->bind_int64(1, 1);
  EXPECT_TRUE(stmt->step().ok());
}

TEST(Transaction, RollsBackUnlessCommitted) {
  Connection c = memory();
  ASSERT_TRUE(c.exec("CREATE TABLE t (x INTEGER)").ok());
  {
    auto tx = Transaction::begin(c);
    ASSERT_TRUE(tx.ok());
    ASSERT_TRUE(c.exec("INSERT INTO t VALUES (1)").ok());
  }
  EXPECT_EQ(*c.query_int64("SELECT count(*) FROM t"), 0);
  {
    auto tx = Transaction::begin(c);
    ASSERT_TRUE(c.exec("INSERT INTO t VALUES (1)").ok());
    ASSERT_TRUE(tx->commit().ok());
    EXPECT_FALSE(tx->active());
  }
  EXPECT_EQ(*c.query_int64("SELECT count(*) FROM t"), 1);
  EXPECT_TRUE(sqlite3_get_autocommit(c.handle()));
}

}  // namespace
}  // namespace bead::db
