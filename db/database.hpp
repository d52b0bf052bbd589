#pragma once

// An open, configured and migrated connection to a Bead database file.
//
// Database::open(path):
//   - opens (creating the file when allowed; the caller creates missing directories),
//   - checks, before writing anything, that the file is an SQLite database ("db_not_a_database"),
//     that it is not read-only ("db_read_only"), that it is a Bead database or empty
//     ("db_not_bead"), and that its schema version is not newer than this build's
//     ("db_newer_version", naming both versions) — a refused file is left byte-for-byte as it
//     was,
//   - sets journal_mode=WAL, synchronous=NORMAL, foreign_keys=ON and the busy timeout,
//   - applies pending migrations (db/migrations.hpp).
// Other errors carry the codes listed in db/connection.hpp.

#include <string>
#include <utility>

#include "db/connection.hpp"
#include "engine/core/result.hpp"

namespace bead::db {

struct OpenOptions {
  int busy_timeout_ms = 5000;     // how long a statement waits for another connection's lock
  bool create_if_missing = true;  // false: a missing file is "db_cannot_open"
};

// The checks open() makes before writing anything, which only read the file: that it is an
// SQLite database ("db_not_a_database"), a Bead database ("db_not_bead"; an empty database,
// with no tables, application_id and user_version 0, passes when `allow_empty`), and not of a
// newer schema version ("db_newer_version"). `path` is for the messages. Used by open() and by
// the read-only tools (db/backup.hpp, db/integrity.hpp).
engine::Status check_bead_file(Connection& connection, const std::string& path, bool allow_empty);

// Opens an existing Bead database read-only (SQLITE_OPEN_READONLY: nothing is ever written to
// the file; SQLite may create its -wal and -shm files when they are missing) and makes the
// checks of check_bead_file (an empty database is refused). A missing file is
// "db_cannot_open". For tools that read a database a server may be writing (WAL: they hold
// neither the server nor each other up).
engine::Result<Connection> open_read_only(const std::string& path, int busy_timeout_ms = 5000);

class Database {
 public:
  static engine::Result<Database> open(const std::string& path, const OpenOptions& options = {});
  // An existing Bead database through open_read_only(): never migrated, never written.
  static engine::Result<Database> open_existing_read_only(const std::string& path);

  Database(Database&&) noexcept = default;
  Database& operator=(Database&&) noexcept = default;

  Connection& connection() { return connection_; }
  const std::string& path() const { return path_; }

 private:
  Database(Connection connection, std::string path)
      : connection_(std::move(connection)), path_(std::move(path)) {}

  Connection connection_;
  std::string path_;
};

}  // namespace bead::db
