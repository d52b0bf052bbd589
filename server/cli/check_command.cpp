#include "server/cli/check_command.hpp"

#include <chrono>
#include <cmath>
#include <iostream>

namespace bead::server {

nlohmann::ordered_json integrity_report_to_json(const db::IntegrityReport& report, double seconds) {
  nlohmann::ordered_json out{{"integrity", report.ok() ? "ok" : "failed"}};
  if (!report.ok()) out["problems"] = report.problems;
  out["schema_version"] = report.schema_version;
  out["pages"] = report.pages;
  out["bytes"] = report.pages * report.page_size;
  out["seconds"] = std::round(seconds * 1e6) / 1e6;
  return out;
}

int run_check(const CheckOptions& options) {
  const auto started = std::chrono::steady_clock::now();
  auto report = db::check_database_file(options.db_path);
  if (!report) {
    std::cerr << "bead check: " << report.error().message << "\n";
    return 2;
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  std::cout << integrity_report_to_json(*report, seconds).dump() << std::endl;
  return report->ok() ? 0 : 1;
}

Command add_check_command(CLI::App& bead) {
  return make_command<CheckOptions>(
      bead, "check", "Check the database's integrity and foreign keys (read-only)",
      [](CLI::App& app, CheckOptions& o) {
        app.add_option("--db", o.db_path, "SQLite database file (only read)")
            ->capture_default_str();
      },
      run_check);
}

}  // namespace bead::server
