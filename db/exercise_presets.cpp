// Store's exercise presets (db/store.hpp): versioned, shipped ones beside the therapists' own.
#include "db/clock.hpp"
#include "db/store.hpp"
#include "db/store_rows.hpp"

namespace bead::db {
namespace {

constexpr std::string_view kPresetColumns =
    "SELECT p.id, p.key, p.version, p.name, p.goal, p.purpose, p.exercise_json, p.shipped, "
    "p.created_by, u.username, p.created_at FROM exercise_presets p "
    "LEFT JOIN users u ON u.id = p.created_by";

engine::Result<ExercisePresetRecord> read_preset(const Statement& stmt) {
  ExercisePresetRecord p;
  p.id = stmt.column_int64(0);
  p.key = stmt.column_text(1);
  p.version = stmt.column_int64(2);
  p.name = stmt.column_text(3);
  p.goal = stmt.column_text(4);
  p.purpose = stmt.column_text(5);
  p.exercise_json = stmt.column_text(6);
  p.shipped = stmt.column_int64(7) != 0;
  p.created_by = stmt.column_optional_int64(8);
  p.created_by_username = stmt.column_optional_text(9);
  p.created_at = stmt.column_text(10);
  return p;
}

engine::Status insert_preset(Connection& db, const NewExercisePreset& p, std::int64_t version,
                             bool or_ignore) {
  auto stmt = db.prepare(std::string("INSERT ") + (or_ignore ? "OR IGNORE " : "") +
                         "INTO exercise_presets (key, version, name, goal, purpose, "
                         "exercise_json, shipped, created_by, created_at) "
                         "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9)");
  if (!stmt) return stmt.error();
  stmt->bind_text(1, p.key);
  stmt->bind_int64(2, version);
  stmt->bind_text(3, p.name);
  stmt->bind_text(4, p.goal);
  stmt->bind_text(5, p.purpose);
  stmt->bind_text(6, p.exercise_json);
  stmt->bind_bool(7, p.shipped);
  stmt->bind_optional_int64(8, p.created_by);
  stmt->bind_text(9, utc_now_iso8601());
  return stmt->run();
}

}  // namespace

engine::Result<ExercisePresetRecord> Store::add_exercise_preset(const NewExercisePreset& p) {
  auto& db = database_.connection();
  auto tx = Transaction::begin(db, Transaction::Mode::immediate);
  if (!tx) return tx.error();
  auto stmt = db.prepare("SELECT COALESCE(MAX(version), 0) FROM exercise_presets WHERE key = ?1");
  if (!stmt) return stmt.error();
  stmt->bind_text(1, p.key);
  auto row = stmt->step();
  if (!row) return row.error();
  const std::int64_t version = stmt->column_int64(0) + 1;
  if (auto status = insert_preset(db, p, version, false); !status) return status.error();
  const std::int64_t id = db.last_insert_rowid();
  if (auto status = tx->commit(); !status) return status.error();
  return get_exercise_preset(id);
}

engine::Result<bool> Store::add_shipped_exercise_preset(const NewExercisePreset& p,
                                                        std::int64_t version) {
  auto& db = database_.connection();
  if (auto status = insert_preset(db, p, version, true); !status) return status.error();
  return db.changes() > 0;
}

engine::Result<std::vector<ExercisePresetRecord>> Store::list_exercise_presets(
    std::optional<std::int64_t> created_by) {
  auto& db = database_.connection();
  auto stmt = db.prepare(
      std::string(kPresetColumns) +
      " WHERE p.version = (SELECT MAX(version) FROM exercise_presets q WHERE q.key = p.key)"
      " AND (?1 IS NULL OR p.shipped = 1 OR p.created_by = ?1)"
      " ORDER BY p.shipped DESC, p.goal, p.name, p.id");
  if (!stmt) return stmt.error();
  stmt->bind_optional_int64(1, created_by);
  return rows::collect<ExercisePresetRecord>(*stmt, read_preset);
}

engine::Result<ExercisePresetRecord> Store::get_exercise_preset(std::int64_t id) {
  return rows::read_by_id<ExercisePresetRecord>(database_.connection(),
                                                std::string(kPresetColumns) + " WHERE p.id = ?1",
                                                id, "exercise preset", read_preset);
}

}  // namespace bead::db
