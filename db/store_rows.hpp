#pragma once

// Reading rows, for the files that implement db::Store (store.cpp, clinical_scores.cpp).

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "db/connection.hpp"
#include "db/statement.hpp"
#include "db/transaction.hpp"
#include "engine/core/result.hpp"

namespace bead::db::rows {

using engine::Error;
using engine::Result;

inline Error not_found(std::string what, std::int64_t id, std::string field) {
  return Error{engine::ErrorCode::not_found, what + " " + std::to_string(id) + " does not exist",
               std::move(field)};
}

// Binds the one parameter (an id) and returns whether the query yields a row.
inline Result<bool> exists(Connection& connection, std::string_view sql, std::int64_t id) {
  auto stmt = connection.prepare(sql);
  if (!stmt) return stmt.error();
  stmt->bind_int64(1, id);
  return stmt->step();
}

// The one row `sql` (ending in "id = ?1") finds for `id`, read by `read`; "not_found" naming
// `what` without it.
template <class T, class Read>
Result<T> read_by_id(Connection& connection, const std::string& sql, std::int64_t id,
                     const char* what, Read read) {
  auto stmt = connection.prepare(sql);
  if (!stmt) return stmt.error();
  stmt->bind_int64(1, id);
  auto row = stmt->step();
  if (!row) return row.error();
  if (!*row) return not_found(what, id, "id");
  return read(*stmt);
}

template <class T, class Read>
Result<std::vector<T>> collect(Statement& stmt, Read read) {
  std::vector<T> rows;
  for (;;) {
    auto row = stmt.step();
    if (!row) return row.error();
    if (!*row) break;
    Result<T> item = read(stmt);
    if (!item) return item.error();
    rows.push_back(std::move(item.value()));
  }
  return rows;
}

// The rows `sql` (a SELECT with ?1 the patient's id) reads for one patient, in one snapshot with
// the check that the patient exists ("not_found", field patient_id, when it does not).
template <class T, class Read>
Result<std::vector<T>> rows_of_patient(Connection& db, const std::string& sql,
                                       std::int64_t patient_id, Read read) {
  auto tx = Transaction::begin(db, Transaction::Mode::deferred);
  if (!tx) return tx.error();
  auto found = exists(db, "SELECT 1 FROM patients WHERE id = ?1", patient_id);
  if (!found) return found.error();
  if (!*found) return not_found("patient", patient_id, "patient_id");
  auto stmt = db.prepare(sql);
  if (!stmt) return stmt.error();
  stmt->bind_int64(1, patient_id);
  return collect<T>(*stmt, read);
}

}  // namespace bead::db::rows
