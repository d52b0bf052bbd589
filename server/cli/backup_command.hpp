#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "db/backup.hpp"
#include "server/cli/command.hpp"

namespace bead::server {

struct BackupOptions {
  std::string db_path = "data/bead.db";
  std::string out_path;  // required
  bool force = false;    // replace an existing --out
};

// The one-line summary printed by `bead backup`:
// {"out": FILE, "pages": N, "bytes": N, "seconds": S, "schema_version": V, "integrity": "ok"}.
nlohmann::ordered_json backup_summary_to_json(const db::BackupSummary& summary,
                                              const std::string& out);

// `bead backup --db FILE --out FILE [--force]`: an online copy of the database (db/backup.hpp),
// safe while `bead serve` runs on it; the summary on stdout. Errors on stderr, naming the option
// (`--out: 'x.db' already exists ...`), exit status 2.
int run_backup(const BackupOptions& options);

// `bead backup --db FILE --out FILE [--force]`.
Command add_backup_command(CLI::App& bead);

}  // namespace bead::server
