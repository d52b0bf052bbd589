#include "db/statement_cache.hpp"

#include <gtest/gtest.h>

#include "db/connection.hpp"

namespace bead::db {
namespace {

Connection memory() {
  auto c = Connection::open(":memory:", SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE);
  EXPECT_TRUE(c.ok());
  return std::move(c.value());
}

TEST(StatementCache, ASecondPrepareOfTheSameTextReusesTheStatementWithFreshBindings) {
  Connection c = memory();
  ASSERT_TRUE(c.exec("CREATE TABLE t (i INTEGER)").ok());
  ASSERT_TRUE(c.exec("INSERT INTO t VALUES (1), (2), (3)").ok());
  const char* sql = "SELECT count(*) FROM t WHERE i >= ?1";
  {
    auto s = c.prepare(sql);
    ASSERT_TRUE(s.ok());
    s->bind_int64(1, 2);
    ASSERT_TRUE(*s->step());
    EXPECT_EQ(s->column_int64(0), 2);
  }  // back to the cache, mid-result
  sqlite3_stmt* only = sqlite3_next_stmt(c.handle(), nullptr);
  ASSERT_NE(only, nullptr);
  EXPECT_EQ(sqlite3_next_stmt(c.handle(), only), nullptr);
  EXPECT_EQ(sqlite3_stmt_busy(only), 0) << "reset when given back";
  {
    auto s = c.prepare(sql);
    ASSERT_TRUE(s.ok());
    EXPECT_EQ(sqlite3_next_stmt(c.handle(), nullptr), only);  // the same one, no new one
    EXPECT_EQ(sqlite3_next_stmt(c.handle(), only), nullptr);
    ASSERT_TRUE(*s->step());
    EXPECT_EQ(s->column_int64(0), 0) << "the binding was cleared (NULL: no row is >= NULL)";
  }
}

TEST(StatementCache, NestedQueriesOfTheSameTextGetTheirOwnStatements) {
  Connection c = memory();
  auto a = c.prepare("SELECT 1");
  auto b = c.prepare("SELECT 1");
  ASSERT_TRUE(a.ok() && b.ok());
  ASSERT_TRUE(*a->step());
  ASSERT_TRUE(*b->step());
  EXPECT_EQ(a->column_int64(0), 1);
  EXPECT_EQ(b->column_int64(0), 1);
  sqlite3_stmt* first = sqlite3_next_stmt(c.handle(), nullptr);
  ASSERT_NE(first, nullptr);
  EXPECT_NE(sqlite3_next_stmt(c.handle(), first), nullptr) << "two statements";
}

TEST(StatementCache, StatementsOutlivingTheirConnectionAreFinalized) {
  auto cache = std::make_shared<StatementCache>();
  Connection c = memory();
  sqlite3_stmt* stmt = nullptr;
  ASSERT_EQ(sqlite3_prepare_v2(c.handle(), "SELECT 2", -1, &stmt, nullptr), SQLITE_OK);
  cache->give_back(stmt);
  EXPECT_EQ(cache->idle(), 1u);
  EXPECT_EQ(cache->take("SELECT 2"), stmt);
  EXPECT_EQ(cache->take("SELECT 2"), nullptr);
  cache->close();
  cache->give_back(stmt);  // finalized, not kept
  EXPECT_EQ(cache->idle(), 0u);
  EXPECT_EQ(sqlite3_next_stmt(c.handle(), nullptr), nullptr);
}

}  // namespace
}  // namespace bead::db
