#include "db/integrity.hpp"

#include <utility>

#include "db/database.hpp"
#include "db/migrations.hpp"
#include "db/statement.hpp"
#include "db/transaction.hpp"

namespace bead::db {

using engine::Error;
using engine::Result;
using engine::Status;

namespace {

// Appends a line for every row of `sql` that `describe` reports (an empty line: none). A
// db_corrupt failure part-way is itself a problem.
template <class Describe>
Status collect_problems(Connection& connection, const std::string& sql,
                        std::vector<std::string>& out, Describe describe) {
  auto stmt = connection.prepare(sql);
  if (!stmt) return stmt.error();
  for (;;) {
    auto row = stmt->step();
    if (!row) {
      if (row.error().code != engine::ErrorCode::db_corrupt) return row.error();
      out.push_back(row.error().message);
      return engine::Ok{};
    }
    if (!*row) return engine::Ok{};
    std::string line = describe(*stmt);
    if (!line.empty()) out.push_back(std::move(line));
  }
}

Status collect_integrity(Connection& connection, const std::string& sql,
                         std::vector<std::string>& out) {
  return collect_problems(connection, sql, out, [](const Statement& stmt) {
    std::string line = stmt.column_text(0);
    return line == "ok" ? std::string() : line;
  });
}

Status collect_foreign_keys(Connection& connection, std::vector<std::string>& out) {
  // Columns: table, rowid (NULL for a WITHOUT ROWID table), parent table, foreign key id.
  return collect_problems(connection, "PRAGMA foreign_key_check", out, [](const Statement& stmt) {
    std::string line = "foreign key: " + stmt.column_text(0);
    if (auto rowid = stmt.column_optional_int64(1)) line += " rowid " + std::to_string(*rowid);
    return line + " refers to a missing " + stmt.column_text(2) + " row";
  });
}

}  // namespace

Result<IntegrityReport> check_integrity(Connection& connection, int max_problems) {
  IntegrityReport report;
  auto tx = Transaction::begin(connection, Transaction::Mode::deferred);
  if (!tx) return tx.error();
  auto version = schema_version(connection);
  if (!version) {
    if (version.error().code != engine::ErrorCode::db_corrupt) return version.error();
    report.problems.push_back(version.error().message);
    return report;
  }
  report.schema_version = *version;
  auto pages = connection.query_int64("PRAGMA page_count");
  if (!pages) return pages.error();
  report.pages = *pages;
  auto page_size = connection.query_int64("PRAGMA page_size");
  if (!page_size) return page_size.error();
  report.page_size = *page_size;

  auto checked = collect_integrity(
      connection,
      "PRAGMA integrity_check(" + std::to_string(max_problems > 0 ? max_problems : 1) + ")",
      report.problems);
  if (!checked) return checked.error();
  checked = collect_foreign_keys(connection, report.problems);
  if (!checked) return checked.error();
  tx->rollback();  // read only: nothing to commit
  return report;
}

Result<IntegrityReport> check_database_file(const std::string& path, int busy_timeout_ms) {
  auto connection = open_read_only(path, busy_timeout_ms);
  if (!connection) {
    if (connection.error().code != engine::ErrorCode::db_corrupt) return connection.error();
    IntegrityReport report;
    report.problems.push_back(connection.error().message);
    return report;
  }
  return check_integrity(*connection);
}

}  // namespace bead::db
