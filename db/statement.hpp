#pragma once

// RAII wrapper around a prepared sqlite3_stmt. Bind errors are remembered and reported by the
// next step()/run(), so call sites bind without checking each value. Parameter and column
// indexes follow SQLite: parameters from 1, columns from 0. A statement of a StatementCache
// (Connection::prepare) goes back to it when destroyed instead of being finalized.

#include <sqlite3.h>

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>

#include "db/statement_cache.hpp"
#include "engine/core/result.hpp"

namespace bead::db {

class Statement {
 public:
  Statement() = default;
  Statement(sqlite3* db, sqlite3_stmt* stmt, std::shared_ptr<StatementCache> cache = nullptr)
      : db_(db), stmt_(stmt), cache_(std::move(cache)) {}
  ~Statement();
  Statement(Statement&& other) noexcept;
  Statement& operator=(Statement&& other) noexcept;
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  bool is_prepared() const { return stmt_ != nullptr; }

  void bind_int64(int index, std::int64_t value);
  void bind_double(int index, double value);
  void bind_text(int index, std::string_view value);               // copied by SQLite
  void bind_blob(int index, std::span<const std::uint8_t> value);  // not copied: keep it alive
  void bind_null(int index);
  void bind_bool(int index, bool value) { bind_int64(index, value ? 1 : 0); }
  void bind_optional_int64(int index, const std::optional<std::int64_t>& value);
  void bind_optional_double(int index, const std::optional<double>& value);
  void bind_optional_text(int index, const std::optional<std::string>& value);

  // Advances: true when a row is available, false when the statement has finished.
  engine::Result<bool> step();
  // Steps to completion (ignoring rows) and resets, keeping the bindings.
  engine::Status run();
  // Resets the statement for another execution and clears its bindings.
  void reset();

  bool column_is_null(int column) const;
  std::int64_t column_int64(int column) const;
  double column_double(int column) const;
  std::string column_text(int column) const;
  std::optional<std::string> column_optional_text(int column) const;
  std::optional<std::int64_t> column_optional_int64(int column) const;
  std::optional<double> column_optional_double(int column) const;
  // Valid until the next step/reset.
  std::span<const std::uint8_t> column_blob(int column) const;

  // The SQL text, for error messages.
  std::string_view sql() const;

 private:
  void note_bind(int rc, int index);
  void release();  // back to the cache, or finalized

  sqlite3* db_ = nullptr;
  sqlite3_stmt* stmt_ = nullptr;
  std::shared_ptr<StatementCache> cache_;
  int bind_rc_ = SQLITE_OK;
  int bind_index_ = 0;
};

}  // namespace bead::db
