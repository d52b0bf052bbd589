#pragma once

// Small RAII wrapper around an sqlite3 connection, and the mapping of SQLite result codes to
// bead::engine::Error values. A Connection is used by one thread at a time (each Store and the
// RecordingWriter own their own); it may be handed to another thread between uses.
//
// Error codes produced here (Error::code):
//   db_busy            the database stayed locked for longer than the busy timeout
//   db_constraint      a NOT NULL / CHECK / UNIQUE / PRIMARY KEY constraint failed
//   db_foreign_key     a FOREIGN KEY constraint failed (a referenced row does not exist)
//   db_read_only       the file (or its directory) cannot be written
//   db_cannot_open     the file cannot be opened (missing directory, permissions, ...)
//   db_not_a_database  the file exists but is not an SQLite database
//   db_corrupt         the database file is damaged
//   db_full            the disk is full
//   db_error           anything else

#include <sqlite3.h>

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

#include "db/statement.hpp"
#include "engine/core/result.hpp"

namespace bead::db {

// An Error for the SQLite result code `rc` on `db` (db may be null), with the message
// "<context>: <sqlite message>".
engine::Error sqlite_error(sqlite3* db, int rc, std::string_view context);

class Connection {
 public:
  // Opens `path` with sqlite3_open_v2 `flags` (SQLITE_OPEN_*). Extended result codes are on.
  static engine::Result<Connection> open(const std::string& path, int flags);

  Connection() = default;
  ~Connection();
  Connection(Connection&& other) noexcept;
  Connection& operator=(Connection&& other) noexcept;
  Connection(const Connection&) = delete;
  Connection& operator=(const Connection&) = delete;

  bool is_open() const { return db_ != nullptr; }
  sqlite3* handle() const { return db_; }

  // Runs one or more ';'-separated statements that return no rows of interest.
  engine::Status exec(const std::string& sql, std::string_view context = {});
  // Prepares one statement, or takes the idle one prepared earlier from the same text (see
  // db/statement_cache.hpp). `persistent` hints SQLite that it will be reused many times.
  engine::Result<Statement> prepare(std::string_view sql, bool persistent = false);
  // Runs a query that returns a single integer (e.g. "PRAGMA user_version").
  engine::Result<std::int64_t> query_int64(std::string_view sql);

  std::int64_t last_insert_rowid() const;
  int changes() const;

  // Closes the connection (also done by the destructor).
  void close();

 private:
  explicit Connection(sqlite3* db) : db_(db), cache_(std::make_shared<StatementCache>()) {}

  sqlite3* db_ = nullptr;
  std::shared_ptr<StatementCache> cache_;  // shared with the statements it lent
};

}  // namespace bead::db
