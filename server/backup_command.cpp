#include "server/backup_command.hpp"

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

}  // namespace bead::server
