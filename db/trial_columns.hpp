// The columns of a stored trial, written once: the writer's INSERT and the store's SELECT are
// made from this one list, so a value is always bound and read under the same column's name.
#pragma once

#include <string>

#include "db/statement.hpp"
#include "db/trial_row.hpp"
#include "engine/core/result.hpp"

namespace bead::db {

// "INSERT INTO trials (session_id, idx, …) VALUES (?1, ?2, …)".
const std::string& trial_insert_sql();
// "SELECT session_id, idx, … FROM trials " (the caller adds WHERE and ORDER BY).
const std::string& trial_select_sql();

// Binds every column of `row` to trial_insert_sql's parameters.
void bind_trial(Statement& insert, const TrialRow& row);
// The row trial_select_sql's statement is on; "db_corrupt" for a kind, mode or outcome this
// version does not know.
engine::Result<TrialRow> read_trial(const Statement& select);

}  // namespace bead::db
