// Store's clinical scale scores (db/store.hpp): dated scores of a patient, as entered.
#include "db/clock.hpp"
#include "db/store.hpp"
#include "db/store_rows.hpp"

namespace bead::db {
namespace {

constexpr std::string_view kScoreColumns =
    "SELECT c.id, c.patient_id, c.scale, c.assessed_on, c.part, c.score, c.notes, "
    "c.recorded_by, u.username, c.created_at FROM clinical_scores c "
    "LEFT JOIN users u ON u.id = c.recorded_by";

engine::Result<ClinicalScoreRecord> read_score(const Statement& stmt) {
  ClinicalScoreRecord c;
  c.id = stmt.column_int64(0);
  c.patient_id = stmt.column_int64(1);
  c.scale = stmt.column_text(2);
  c.assessed_on = stmt.column_text(3);
  c.part = stmt.column_optional_text(4);
  c.score = stmt.column_double(5);
  c.notes = stmt.column_text(6);
  c.recorded_by = stmt.column_optional_int64(7);
  c.recorded_by_username = stmt.column_optional_text(8);
  c.created_at = stmt.column_text(9);
  return c;
}

}  // namespace

engine::Result<ClinicalScoreRecord> Store::add_clinical_score(const NewClinicalScore& score) {
  auto& db = database_.connection();
  auto stmt = db.prepare(
      "INSERT INTO clinical_scores (patient_id, scale, assessed_on, part, score, notes, "
      "recorded_by, created_at) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8)");
  if (!stmt) return stmt.error();
  stmt->bind_int64(1, score.patient_id);
  stmt->bind_text(2, score.scale);
  stmt->bind_text(3, score.assessed_on);
  stmt->bind_optional_text(4, score.part);
  stmt->bind_double(5, score.score);
  stmt->bind_text(6, score.notes);
  stmt->bind_optional_int64(7, score.recorded_by);
  stmt->bind_text(8, utc_now_iso8601());
  if (auto status = stmt->run(); !status) {
    if (status.error().code == engine::ErrorCode::db_foreign_key)
      return rows::not_found("patient", score.patient_id, "patient_id");
    return status.error();
  }
  return rows::read_by_id<ClinicalScoreRecord>(db, std::string(kScoreColumns) + " WHERE c.id = ?1",
                                               db.last_insert_rowid(), "clinical score",
                                               read_score);
}

engine::Result<std::vector<ClinicalScoreRecord>> Store::list_clinical_scores(
    std::int64_t patient_id) {
  return rows::rows_of_patient<ClinicalScoreRecord>(
      database_.connection(),
      std::string(kScoreColumns) + " WHERE c.patient_id = ?1 ORDER BY c.assessed_on, c.id",
      patient_id, read_score);
}

engine::Status Store::delete_clinical_score(std::int64_t patient_id, std::int64_t score_id) {
  auto& db = database_.connection();
  auto stmt = db.prepare("DELETE FROM clinical_scores WHERE id = ?1 AND patient_id = ?2");
  if (!stmt) return stmt.error();
  stmt->bind_int64(1, score_id);
  stmt->bind_int64(2, patient_id);
  if (auto status = stmt->run(); !status) return status;
  if (db.changes() == 0) return rows::not_found("clinical score", score_id, "score_id");
  return engine::Ok{};
}

}  // namespace bead::db
