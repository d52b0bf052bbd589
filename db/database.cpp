#include "db/database.hpp"

#include <filesystem>
#include <system_error>
#include <utility>

#include "db/migrations.hpp"

namespace bead::db {

using engine::Error;
using engine::Result;
using engine::Status;

namespace {

Error with_context(Error error, const std::string& what) {
  error.message = what + ": " + error.message;
  if (error.code == engine::ErrorCode::db_cannot_open ||
      error.code == engine::ErrorCode::db_read_only) {
    error.message +=
        " (bead needs to read and write the file, and to create the -wal and -shm files next to "
        "it: does the directory exist, and is it writable?)";
  }
  return error;
}

// The steps of open() that only read the file. Nothing may write before these pass.
Status check_before_writing(Connection& connection, const std::string& path) {
  if (sqlite3_db_readonly(connection.handle(), "main") == 1) {
    return Error{engine::ErrorCode::db_read_only,
                 "database '" + path +
                     "' is read-only; bead needs to write to the file and to its directory "
                     "(check the permissions, or copy the file somewhere writable)",
                 ""};
  }
  return check_bead_file(connection, path, true);
}

}  // namespace

Status check_bead_file(Connection& connection, const std::string& path, bool allow_empty) {
  const std::string instead = allow_empty ? ", or of a file that does not exist yet" : "";
  // The first read of the file: fails with SQLITE_NOTADB when it is not a database.
  auto tables = connection.query_int64("SELECT count(*) FROM sqlite_schema");
  if (!tables) {
    if (tables.error().code == engine::ErrorCode::db_not_a_database) {
      return Error{engine::ErrorCode::db_not_a_database,
                   "'" + path +
                       "' is not an SQLite database (it was left unchanged); pass the path of a "
                       "Bead database" +
                       instead,
                   ""};
    }
    return with_context(tables.error(), "reading database '" + path + "'");
  }
  auto application_id = connection.query_int64("PRAGMA application_id");
  if (!application_id) return with_context(application_id.error(), "reading '" + path + "'");
  auto version = schema_version(connection);
  if (!version) return with_context(version.error(), "reading '" + path + "'");

  const bool is_bead = *application_id == kBeadApplicationId;
  const bool is_empty = *application_id == 0 && *version == 0 && *tables == 0;
  if (!is_bead && !(allow_empty && is_empty)) {
    const std::string what = is_empty
                                 ? "an empty SQLite database, not a Bead database"
                                 : "an SQLite database of another application (application_id " +
                                       std::to_string(*application_id) + ")";
    return Error{engine::ErrorCode::db_not_bead,
                 "'" + path + "' is " + what +
                     "; it was left unchanged. Pass the path of a Bead database" + instead,
                 ""};
  }
  if (*version > latest_schema_version()) {
    return newer_version_error(path, *version, latest_schema_version());
  }
  return engine::Ok{};
}

Result<Connection> open_read_only(const std::string& path, int busy_timeout_ms) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    return Error{engine::ErrorCode::db_cannot_open,
                 "database '" + path +
                     "' does not exist; pass the path of a Bead database (the "
                     "--db of bead serve)",
                 ""};
  }
  auto opened = Connection::open(path, SQLITE_OPEN_READONLY | SQLITE_OPEN_NOMUTEX);
  if (!opened) {
    Error error = opened.error();
    error.message += " (is the file readable?)";
    return error;
  }
  Connection connection = std::move(opened.value());
  if (sqlite3_busy_timeout(connection.handle(), busy_timeout_ms) != SQLITE_OK) {
    return Error{engine::ErrorCode::db_error, "cannot set the busy timeout on '" + path + "'", ""};
  }
  auto checked = check_bead_file(connection, path, false);
  if (!checked) return checked.error();
  return connection;
}

Result<Database> Database::open(const std::string& path, const OpenOptions& options) {
  int flags = SQLITE_OPEN_READWRITE | SQLITE_OPEN_NOMUTEX;
  if (options.create_if_missing) flags |= SQLITE_OPEN_CREATE;
  auto opened = Connection::open(path, flags);
  if (!opened) return with_context(opened.error(), "opening the database");
  Connection connection = std::move(opened.value());

  // Connection settings first (they do not touch the file).
  if (sqlite3_busy_timeout(connection.handle(), options.busy_timeout_ms) != SQLITE_OK) {
    return Error{engine::ErrorCode::db_error, "cannot set the busy timeout on '" + path + "'", ""};
  }
  auto status = connection.exec("PRAGMA foreign_keys = ON", "enabling foreign keys");
  if (!status) return status.error();
  auto fk = connection.query_int64("PRAGMA foreign_keys");
  if (!fk || *fk != 1) {
    return Error{engine::ErrorCode::db_error, "this SQLite library does not enforce foreign keys",
                 ""};
  }

  status = check_before_writing(connection, path);
  if (!status) return status.error();

  // WAL: readers do not block the writer and the writer does not block readers.
  {
    auto mode = connection.prepare("PRAGMA journal_mode = WAL");
    if (!mode) return mode.error();
    auto row = mode->step();
    if (!row) return with_context(row.error(), "switching '" + path + "' to WAL mode");
    const std::string journal_mode = *row ? mode->column_text(0) : std::string();
    if (journal_mode != "wal") {
      return Error{engine::ErrorCode::db_error,
                   "cannot switch '" + path + "' to WAL mode (journal_mode is '" + journal_mode +
                       "'); is it on a file system without shared-memory support?",
                   ""};
    }
  }

  status = connection.exec("PRAGMA synchronous = NORMAL", "setting synchronous=NORMAL");
  if (!status) return with_context(status.error(), "configuring '" + path + "'");

  status = apply_migrations(connection);
  if (!status) return with_context(status.error(), "migrating '" + path + "'");

  return Database(std::move(connection), path);
}

engine::Result<Database> Database::open_existing_read_only(const std::string& path) {
  auto connection = open_read_only(path);
  if (!connection) return connection.error();
  return Database(std::move(*connection), path);
}

}  // namespace bead::db
