#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "db/integrity.hpp"
#include "server/cli/command.hpp"

namespace bead::server {

struct CheckOptions {
  std::string db_path = "data/bead.db";
};

// What `bead check` prints: {"integrity": "ok", "schema_version": V, "pages": N, "bytes": N,
// "seconds": S}, or with "integrity": "failed" and "problems": [text, ...].
nlohmann::ordered_json integrity_report_to_json(const db::IntegrityReport& report, double seconds);

// `bead check --db FILE`: PRAGMA integrity_check and foreign_key_check on the database, opened
// read-only (safe while `bead serve` runs on it). Exit status 0 when sound, 1 when problems
// were found (listed on stdout), 2 when the file cannot be checked (missing, not a Bead
// database, newer schema: on stderr).
int run_check(const CheckOptions& options);

// `bead check --db FILE`.
Command add_check_command(CLI::App& bead);

}  // namespace bead::server
