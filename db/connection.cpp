#include "db/connection.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <utility>

#include "db/statement.hpp"

namespace bead::db {

using engine::Error;
using engine::Result;
using engine::Status;

Error sqlite_error(sqlite3* db, int rc, std::string_view context) {
  const int primary = rc & 0xff;
  engine::ErrorCode code = engine::ErrorCode::db_error;
  switch (primary) {
    case SQLITE_BUSY:
    case SQLITE_LOCKED:
      code = engine::ErrorCode::db_busy;
      break;
    case SQLITE_CONSTRAINT:
      code = rc == SQLITE_CONSTRAINT_FOREIGNKEY ? engine::ErrorCode::db_foreign_key
                                                : engine::ErrorCode::db_constraint;
      break;
    case SQLITE_READONLY:
      code = engine::ErrorCode::db_read_only;
      break;
    case SQLITE_CANTOPEN:
      code = engine::ErrorCode::db_cannot_open;
      break;
    case SQLITE_NOTADB:
      code = engine::ErrorCode::db_not_a_database;
      break;
    case SQLITE_CORRUPT:
      code = engine::ErrorCode::db_corrupt;
      break;
    case SQLITE_FULL:
      code = engine::ErrorCode::db_full;
      break;
    default:
      break;
  }
  // sqlite3_errmsg describes the most recent failure on `db`, which is `rc` when called right
  // after it; fall back to the generic text for the code otherwise.
  std::string detail =
      db != nullptr && sqlite3_errcode(db) != SQLITE_OK ? sqlite3_errmsg(db) : sqlite3_errstr(rc);
  std::string message;
  if (!context.empty()) {
    message.append(context);
    message.append(": ");
  }
  message.append(detail);
  return Error{std::move(code), std::move(message), ""};
}

namespace {

// A database file made here holds patients' records: readable by its owner only. SQLite gives
// its -wal, -shm and journal files the database file's permissions.
void create_private_file(const std::string& path, int flags) {
  if ((flags & SQLITE_OPEN_CREATE) == 0 || (flags & (SQLITE_OPEN_MEMORY | SQLITE_OPEN_URI)) != 0 ||
      path.empty() || path == ":memory:" || path.starts_with("file:"))
    return;
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
  if (fd >= 0) ::close(fd);  // an empty file is an empty database; else it exists already
}

}  // namespace

Result<Connection> Connection::open(const std::string& path, int flags) {
  create_private_file(path, flags);
  sqlite3* db = nullptr;
  const int rc = sqlite3_open_v2(path.c_str(), &db, flags, nullptr);
  if (rc != SQLITE_OK) {
    Error error = sqlite_error(db, rc, "cannot open database file '" + path + "'");
    sqlite3_close_v2(db);  // a handle is returned even on failure; null is fine too
    return error;
  }
  sqlite3_extended_result_codes(db, 1);
  return Connection(db);
}

Connection::~Connection() {
  close();
}

Connection::Connection(Connection&& other) noexcept
    : db_(std::exchange(other.db_, nullptr)), cache_(std::move(other.cache_)) {}

Connection& Connection::operator=(Connection&& other) noexcept {
  if (this != &other) {
    close();
    db_ = std::exchange(other.db_, nullptr);
    cache_ = std::move(other.cache_);
  }
  return *this;
}

void Connection::close() {
  if (cache_) {
    cache_->close();
    cache_.reset();
  }
  if (db_ != nullptr) {
    // v2: if a statement is still alive the handle becomes a zombie and is freed with it.
    sqlite3_close_v2(db_);
    db_ = nullptr;
  }
}

Status Connection::exec(const std::string& sql, std::string_view context) {
  char* errmsg = nullptr;
  const int rc = sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &errmsg);
  sqlite3_free(errmsg);  // the same text is available through sqlite3_errmsg
  if (rc != SQLITE_OK)
    return sqlite_error(db_, rc, context.empty() ? std::string_view(sql) : context);
  return engine::Ok{};
}

Result<Statement> Connection::prepare(std::string_view sql, bool persistent) {
  if (cache_) {
    if (sqlite3_stmt* idle = cache_->take(sql)) return Statement(db_, idle, cache_);
  }
  sqlite3_stmt* stmt = nullptr;
  const unsigned flags = persistent ? SQLITE_PREPARE_PERSISTENT : 0u;
  const int rc =
      sqlite3_prepare_v3(db_, sql.data(), static_cast<int>(sql.size()), flags, &stmt, nullptr);
  if (rc != SQLITE_OK) {
    sqlite3_finalize(stmt);
    return sqlite_error(db_, rc, "preparing \"" + std::string(sql) + "\"");
  }
  return Statement(db_, stmt, cache_);
}

Result<std::int64_t> Connection::query_int64(std::string_view sql) {
  auto stmt = prepare(sql);
  if (!stmt) return stmt.error();
  auto row = stmt->step();
  if (!row) return row.error();
  if (!*row)
    return Error{engine::ErrorCode::db_error, "\"" + std::string(sql) + "\" returned no row", ""};
  return stmt->column_int64(0);
}

std::int64_t Connection::last_insert_rowid() const {
  return sqlite3_last_insert_rowid(db_);
}

int Connection::changes() const {
  return sqlite3_changes(db_);
}

}  // namespace bead::db
