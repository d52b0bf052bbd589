#pragma once

// Consistency checks of a Bead database: SQLite's PRAGMA integrity_check (the b-trees, indexes,
// NOT NULL / CHECK constraints and STRICT types) and PRAGMA foreign_key_check (every reference
// names an existing row), both inside one read transaction, so a server may keep writing (WAL)
// while a file is checked and the check sees one consistent snapshot.

#include <cstdint>
#include <string>
#include <vector>

#include "db/connection.hpp"
#include "engine/core/result.hpp"

namespace bead::db {

struct IntegrityReport {
  int schema_version = 0;      // PRAGMA user_version
  std::int64_t pages = 0;      // PRAGMA page_count
  std::int64_t page_size = 0;  // bytes
  // What SQLite reported, one entry per problem: integrity_check's lines, then one line per
  // foreign key violation ("foreign key: trials rowid 12 refers to a missing sessions row").
  // Empty when the database is sound.
  std::vector<std::string> problems;

  bool ok() const { return problems.empty(); }
};

// Checks `connection`'s main database, reporting at most `max_problems` integrity_check lines
// (and as many foreign key violations). A file so damaged that the checks cannot run to the end
// ("db_corrupt") gives a report with that problem rather than an error; other failures (I/O,
// "db_busy") are errors.
engine::Result<IntegrityReport> check_integrity(Connection& connection, int max_problems = 100);

// Opens the Bead database at `path` read-only (db::open_read_only: it is never written) and
// checks it. Errors: those of open_read_only (missing file, not an SQLite or not a Bead
// database, newer schema), except "db_corrupt", which is a report with that problem.
engine::Result<IntegrityReport> check_database_file(const std::string& path,
                                                    int busy_timeout_ms = 5000);

}  // namespace bead::db
