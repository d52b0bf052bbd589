#include "server/cli/backup_command.hpp"

#include <cmath>
#include <iostream>

namespace bead::server {

nlohmann::ordered_json backup_summary_to_json(const db::BackupSummary& summary,
                                              const std::string& out) {
  return nlohmann::ordered_json{{"out", out},
                                {"pages", summary.pages},
                                {"bytes", summary.bytes},
                                {"seconds", std::round(summary.seconds * 1e6) / 1e6},
                                {"schema_version", summary.schema_version},
                                {"integrity", "ok"}};
}

int run_backup(const BackupOptions& options) {
  db::BackupOptions backup;
  backup.overwrite = options.force;
  auto summary = db::backup_database(options.db_path, options.out_path, backup);
  if (!summary) {
    const auto& e = summary.error();
    std::cerr << "bead backup: " << (e.field.empty() ? "" : "--" + e.field + ": ") << e.message
              << "\n";
    return 2;
  }
  std::cout << backup_summary_to_json(*summary, options.out_path).dump() << std::endl;
  return 0;
}

Command add_backup_command(CLI::App& bead) {
  return make_command<BackupOptions>(
      bead, "backup", "Copy the database to a file, safely while bead serve runs on it",
      [](CLI::App& app, BackupOptions& o) {
        app.add_option("--db", o.db_path, "SQLite database file (only read)")
            ->capture_default_str();
        app.add_option("--out", o.out_path, "Backup file to write")->required();
        app.add_flag("--force", o.force, "Replace --out if it exists");
      },
      run_backup);
}

}  // namespace bead::server
