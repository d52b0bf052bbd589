// Store's reach calibrations (db/store.hpp): each workspace fitted for a patient, history kept.
#include "db/clock.hpp"
#include "db/store.hpp"
#include "db/store_rows.hpp"

namespace bead::db {
namespace {

constexpr std::string_view kCalibrationColumns =
    "SELECT c.id, c.patient_id, c.session_id, c.workspace_json, c.points_json, c.point_count, "
    "c.notes, c.recorded_by, u.username, c.created_at FROM reach_calibrations c "
    "LEFT JOIN users u ON u.id = c.recorded_by";

engine::Result<ReachCalibrationRecord> read_calibration(const Statement& stmt) {
  ReachCalibrationRecord c;
  c.id = stmt.column_int64(0);
  c.patient_id = stmt.column_int64(1);
  c.session_id = stmt.column_optional_int64(2);
  c.workspace_json = stmt.column_text(3);
  c.points_json = stmt.column_text(4);
  c.point_count = stmt.column_int64(5);
  c.notes = stmt.column_text(6);
  c.recorded_by = stmt.column_optional_int64(7);
  c.recorded_by_username = stmt.column_optional_text(8);
  c.created_at = stmt.column_text(9);
  return c;
}

}  // namespace

engine::Result<ReachCalibrationRecord> Store::add_reach_calibration(const NewReachCalibration& c) {
  auto& db = database_.connection();
  auto stmt = db.prepare(
      "INSERT INTO reach_calibrations (patient_id, session_id, workspace_json, points_json, "
      "point_count, notes, recorded_by, created_at) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8)");
  if (!stmt) return stmt.error();
  stmt->bind_int64(1, c.patient_id);
  stmt->bind_optional_int64(2, c.session_id);
  stmt->bind_text(3, c.workspace_json);
  stmt->bind_text(4, c.points_json);
  stmt->bind_int64(5, c.point_count);
  stmt->bind_text(6, c.notes);
  stmt->bind_optional_int64(7, c.recorded_by);
  stmt->bind_text(8, utc_now_iso8601());
  if (auto status = stmt->run(); !status) {
    if (status.error().code != engine::ErrorCode::db_foreign_key) return status.error();
    // Which reference is missing: the patient, the session recorded, or the user.
    auto patient = rows::exists(db, "SELECT 1 FROM patients WHERE id = ?1", c.patient_id);
    if (!patient) return patient.error();
    if (!*patient) return rows::not_found("patient", c.patient_id, "patient_id");
    if (c.session_id) {
      auto session = rows::exists(db, "SELECT 1 FROM sessions WHERE id = ?1", *c.session_id);
      if (!session) return session.error();
      if (!*session) return rows::not_found("session", *c.session_id, "session_id");
    }
    return rows::not_found("user", c.recorded_by.value_or(0), "recorded_by");
  }
  return rows::read_by_id<ReachCalibrationRecord>(
      db, std::string(kCalibrationColumns) + " WHERE c.id = ?1", db.last_insert_rowid(),
      "reach calibration", read_calibration);
}

engine::Result<std::vector<ReachCalibrationRecord>> Store::list_reach_calibrations(
    std::int64_t patient_id) {
  return rows::rows_of_patient<ReachCalibrationRecord>(
      database_.connection(),
      std::string(kCalibrationColumns) + " WHERE c.patient_id = ?1 ORDER BY c.id", patient_id,
      read_calibration);
}

engine::Result<std::optional<ReachCalibrationRecord>> Store::latest_reach_calibration(
    std::int64_t patient_id) {
  auto& db = database_.connection();
  auto stmt = db.prepare(std::string(kCalibrationColumns) +
                         " WHERE c.patient_id = ?1 ORDER BY c.id DESC LIMIT 1");
  if (!stmt) return stmt.error();
  stmt->bind_int64(1, patient_id);
  auto row = stmt->step();
  if (!row) return row.error();
  if (!*row) return std::optional<ReachCalibrationRecord>{};
  auto c = read_calibration(*stmt);
  if (!c) return c.error();
  return std::optional<ReachCalibrationRecord>(std::move(*c));
}

}  // namespace bead::db
