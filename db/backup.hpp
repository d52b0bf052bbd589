#pragma once

// Online backup of a Bead database with SQLite's backup API, while a server may be writing to
// it.
//
// backup_database(source, destination):
//   - refuses a destination that exists unless `overwrite` ("output_exists", field "out"), one
//     that is the source itself or a directory ("invalid_field", "out"), one whose -wal file
//     exists (it may be open in a running server: "output_in_use", "out"), and one whose
//     directory does not exist ("db_cannot_open", "out"),
//   - opens the source read-only (db::open_read_only: the source file is never written; a file
//     that is not a Bead database, or of a newer schema, is refused with the db_* codes of
//     db/database.hpp),
//   - holds one read transaction on the source for the whole copy, so the copy is the snapshot
//     of the moment the backup began (everything committed before it, nothing half-written)
//     and is never restarted by the server's commits. In WAL mode this holds no writer up; the
//     server's WAL only cannot be checkpointed past the snapshot until the copy ends,
//   - copies `pages_per_step` pages per sqlite3_backup_step with a pause of `pause_ms` between
//     steps (to leave the disk to the server), into a temporary file next to the destination
//     (DESTINATION.partial-PID), switched to a rollback journal so the copy is one
//     self-contained file,
//   - checks the copy (PRAGMA integrity_check and foreign_key_check; a Bead database of the
//     source's schema version; "db_corrupt" otherwise), syncs it and renames it onto the
//     destination. On any failure the temporary file is removed and the destination is left
//     as it was.

#include <cstdint>
#include <string>

#include "engine/core/result.hpp"

namespace bead::db {

struct BackupOptions {
  bool overwrite = false;      // replace an existing destination
  int pages_per_step = 256;    // 1 MiB per step with 4 KiB pages
  int pause_ms = 2;            // between steps
  int busy_timeout_ms = 5000;  // how long to wait for a lock on the source
};

struct BackupSummary {
  std::int64_t pages = 0;  // pages copied
  std::int64_t bytes = 0;  // size of the copy
  int steps = 0;           // sqlite3_backup_step calls
  double seconds = 0.0;    // wall time: copy, check, sync and rename
  int schema_version = 0;  // of the source (and the copy)
};

engine::Result<BackupSummary> backup_database(const std::string& source,
                                              const std::string& destination,
                                              const BackupOptions& options = {});

}  // namespace bead::db
