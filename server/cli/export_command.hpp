#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "server/cli/command.hpp"

namespace bead::server {

struct ExportOptions {
  std::string db_path = "data/bead.db";
  std::int64_t session_id = 0;
  std::string format = "json";       // json | csv
  std::optional<std::string> table;  // csv: telemetry (default) | trials | events
  std::string out_path = "-";        // '-': stdout
  std::string device_path;           // the device file, as bead serve's; empty: the default
};

// `bead export --db FILE --session N [--format json|csv] [--table T] [--out FILE]
// [--device DEVICE.json]`: the session export of GET /api/sessions/{id}/export, its plan laid
// out for the device the server runs with, streamed to the file (written beside it and renamed
// when complete, so a failed export leaves no partial file) or to stdout. Errors on stderr,
// exit status 2.
int run_export(const ExportOptions& options);

// `bead export --db FILE --session N [--format json|csv] [--table T] [--out FILE]
// [--device DEVICE.json]`.
Command add_export_command(CLI::App& bead);

}  // namespace bead::server
