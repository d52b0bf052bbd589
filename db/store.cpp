#include "db/store.hpp"

#include <algorithm>
#include <array>
#include <limits>
#include <string_view>

#include "db/clock.hpp"
#include "db/patient_choices.hpp"
#include "db/statement.hpp"
#include "db/store_rows.hpp"
#include "db/telemetry_codec.hpp"
#include "db/transaction.hpp"
#include "db/trial_columns.hpp"
#include "engine/core/quoted_list.hpp"

namespace bead::db {

using engine::Error;
using engine::Result;
using engine::SessionEventKind;
using engine::SessionState;
using engine::Status;
using rows::collect;
using rows::exists;
using rows::not_found;
using rows::read_by_id;
using rows::rows_of_patient;

namespace {

constexpr std::array<std::string_view, 2> kPacings = {"realtime", "fast"};

template <class Names>
bool one_of(const Names& names, std::string_view value) {
  return std::find(names.begin(), names.end(), value) != names.end();
}

Error corrupt_row(std::string message) {
  return Error{engine::ErrorCode::db_corrupt, std::move(message), ""};
}

// "not_found" (field session_id) unless the session exists.
engine::Status require_session(Connection& connection, std::int64_t session_id) {
  auto found = exists(connection, "SELECT 1 FROM sessions WHERE id = ?1", session_id);
  if (!found) return found.error();
  if (!*found) return not_found("session", session_id, "session_id");
  return engine::Ok{};
}

constexpr std::string_view kPatientColumns =
    "SELECT id, display_name, birth_year, affected_side, notes, created_at, owner_id, disabled_at, "
    "diagnosis, onset_date, dominant_hand FROM patients";

PatientRecord read_patient(const Statement& stmt) {
  PatientRecord p;
  p.id = stmt.column_int64(0);
  p.display_name = stmt.column_text(1);
  if (auto year = stmt.column_optional_int64(2)) p.birth_year = static_cast<int>(*year);
  p.affected_side = stmt.column_text(3);
  p.notes = stmt.column_text(4);
  p.created_at = stmt.column_text(5);
  p.owner_id = stmt.column_optional_int64(6);
  p.disabled_at = stmt.column_optional_text(7);
  p.diagnosis = stmt.column_text(8);
  p.onset_date = stmt.column_optional_text(9);
  p.dominant_hand = stmt.column_text(10);
  return p;
}

constexpr std::string_view kPlanColumns =
    "SELECT id, patient_id, name, spec_json, created_at FROM plans";

PlanRecord read_plan(const Statement& stmt) {
  PlanRecord p;
  p.id = stmt.column_int64(0);
  p.patient_id = stmt.column_int64(1);
  p.name = stmt.column_optional_text(2);
  p.spec_json = stmt.column_text(3);
  p.created_at = stmt.column_text(4);
  return p;
}

// A LIKE pattern matching `text` anywhere, with '%', '_' and '\' taken literally (ESCAPE '\').
std::string contains_pattern(std::string_view text) {
  std::string out = "%";
  for (const char c : text) {
    if (c == '%' || c == '_' || c == '\\') out.push_back('\\');
    out.push_back(c);
  }
  out.push_back('%');
  return out;
}

constexpr std::string_view kSessionColumns =
    "SELECT s.id, s.patient_id, s.plan_id, p.spec_json, s.patient_model_json, s.pacing, s.state, "
    "s.created_at, s.started_at, s.ended_at, s.end_t_s, s.trials_total, s.deadline_misses, "
    "(SELECT count(*) FROM trials t WHERE t.session_id = s.id AND t.completed = 1), p.name, "
    "s.duration_s, s.created_by, u.username, s.active_s, s.notes, "
    // Its movement trials: returns left out, and a trial cut short by the session's end is not
    // one the patient did or failed.
    "(SELECT count(*) FROM trials t WHERE t.session_id = s.id AND t.is_return = 0 "
    "AND t.outcome <> 'aborted'), "
    "(SELECT count(*) FROM trials t WHERE t.session_id = s.id AND t.is_return = 0 "
    "AND t.outcome IN ('reached', 'caught')), "
    "(SELECT avg(json_extract(t.metrics_json, '$.assistance_ratio')) FROM trials t "
    "WHERE t.session_id = s.id AND t.is_return = 0 AND t.outcome <> 'aborted') "
    "FROM sessions s JOIN plans p ON p.id = s.plan_id LEFT JOIN users u ON u.id = s.created_by";

Result<SessionRecord> read_session(const Statement& stmt) {
  SessionRecord s;
  s.id = stmt.column_int64(0);
  s.patient_id = stmt.column_int64(1);
  s.plan_id = stmt.column_int64(2);
  s.plan_json = stmt.column_text(3);
  s.patient_model_json = stmt.column_text(4);
  s.pacing = stmt.column_text(5);
  const std::string state = stmt.column_text(6);
  const auto parsed = engine::session_state_from_string(state);
  if (!parsed) {
    return corrupt_row("session " + std::to_string(s.id) + " has an unknown state '" + state + "'");
  }
  s.state = *parsed;
  s.created_at = stmt.column_text(7);
  s.started_at = stmt.column_optional_text(8);
  s.ended_at = stmt.column_optional_text(9);
  s.end_t_s = stmt.column_optional_double(10);
  s.trials_total = static_cast<int>(stmt.column_int64(11));
  s.deadline_misses = static_cast<int>(stmt.column_int64(12));
  s.trials_completed = static_cast<int>(stmt.column_int64(13));
  s.plan_name = stmt.column_optional_text(14);
  s.duration_s = stmt.column_optional_double(15);
  s.created_by = stmt.column_optional_int64(16);
  s.created_by_username = stmt.column_optional_text(17);
  s.active_s = stmt.column_optional_double(18);
  s.notes = stmt.column_text(19);
  s.reaches_done = static_cast<int>(stmt.column_int64(20));
  s.reaches_reached = static_cast<int>(stmt.column_int64(21));
  s.mean_assistance_ratio = stmt.column_optional_double(22);
  return s;
}

// The time of the last stored sample of a session, or of its last event, whichever is later.
Result<double> last_session_time(Connection& connection, std::int64_t session_id) {
  double last = 0.0;
  auto block = connection.prepare(
      "SELECT t0_s, data FROM telemetry WHERE session_id = ?1 ORDER BY seq DESC LIMIT 1");
  if (!block) return block.error();
  block->bind_int64(1, session_id);
  auto row = block->step();
  if (!row) return row.error();
  if (*row) {
    last = block->column_double(0);
    auto samples = unpack_samples(block->column_blob(1));
    if (samples && !samples->empty()) last = std::max(last, samples->back().t_s);
  }
  auto event = connection.prepare("SELECT max(t_s) FROM events WHERE session_id = ?1");
  if (!event) return event.error();
  event->bind_int64(1, session_id);
  row = event->step();
  if (!row) return row.error();
  if (*row && !event->column_is_null(0)) last = std::max(last, event->column_double(0));
  return last;
}

}  // namespace

Result<Store> Store::open(const std::string& path, const OpenOptions& options) {
  auto database = Database::open(path, options);
  if (!database) return database.error();
  return Store(std::move(database.value()));
}

// ---- patients ---------------------------------------------------------------------------

namespace {

Status check_patient_choices(const std::optional<std::string>& affected_side,
                             const std::optional<std::string>& dominant_hand) {
  if (affected_side && !one_of(affected_sides(), *affected_side))
    return engine::invalid("affected_side",
                           "affected_side must be " + engine::quoted_list(affected_sides()));
  if (dominant_hand && !one_of(dominant_hands(), *dominant_hand))
    return engine::invalid("dominant_hand",
                           "dominant_hand must be " + engine::quoted_list(dominant_hands()));
  return engine::Ok{};
}

}  // namespace

Result<PatientRecord> Store::create_patient(const NewPatient& patient) {
  if (auto ok = check_patient_choices(patient.affected_side, patient.dominant_hand); !ok)
    return ok.error();
  auto& db = database_.connection();
  auto stmt = db.prepare(
      "INSERT INTO patients (display_name, birth_year, affected_side, notes, created_at, owner_id, "
      "diagnosis, onset_date, dominant_hand) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9)");
  if (!stmt) return stmt.error();
  PatientRecord record;
  record.display_name = patient.display_name;
  record.birth_year = patient.birth_year;
  record.affected_side = patient.affected_side;
  record.notes = patient.notes;
  record.created_at = utc_now_iso8601();
  record.owner_id = patient.owner_id;
  record.diagnosis = patient.diagnosis;
  record.onset_date = patient.onset_date;
  record.dominant_hand = patient.dominant_hand;
  stmt->bind_text(1, record.display_name);
  if (record.birth_year) {
    stmt->bind_int64(2, *record.birth_year);
  } else {
    stmt->bind_null(2);
  }
  stmt->bind_text(3, record.affected_side);
  stmt->bind_text(4, record.notes);
  stmt->bind_text(5, record.created_at);
  stmt->bind_optional_int64(6, record.owner_id);
  stmt->bind_text(7, record.diagnosis);
  stmt->bind_optional_text(8, record.onset_date);
  stmt->bind_text(9, record.dominant_hand);
  auto status = stmt->run();
  if (!status) return status.error();
  record.id = db.last_insert_rowid();
  return record;
}

Result<PatientRecord> Store::get_patient(std::int64_t id) {
  return read_by_id<PatientRecord>(database_.connection(),
                                   std::string(kPatientColumns) + " WHERE id = ?1", id, "patient",
                                   read_patient);
}

Result<std::vector<PatientRecord>> Store::list_patients(const PatientFilter& filter) {
  std::string where;
  const auto also = [&where](std::string_view condition) {
    where += (where.empty() ? " WHERE " : " AND ") + std::string(condition);
  };
  if (filter.owner_id) also("owner_id = ?1");
  if (!filter.include_disabled) also("disabled_at IS NULL");
  if (!filter.text.empty()) also("(display_name LIKE ?2 ESCAPE '\\' OR notes LIKE ?2 ESCAPE '\\')");
  auto stmt = database_.connection().prepare(std::string(kPatientColumns) + where +
                                             " ORDER BY created_at DESC, id DESC");
  if (!stmt) return stmt.error();
  if (filter.owner_id) stmt->bind_int64(1, *filter.owner_id);
  if (!filter.text.empty()) stmt->bind_text(2, contains_pattern(filter.text));
  return collect<PatientRecord>(
      *stmt, [](const Statement& s) -> Result<PatientRecord> { return read_patient(s); });
}

Result<PatientRecord> Store::update_patient(std::int64_t id, const PatientUpdate& update) {
  if (auto ok = check_patient_choices(update.affected_side, update.dominant_hand); !ok)
    return ok.error();
  auto& db = database_.connection();
  // ?3 says whether birth_year is changed at all (its new value ?2 may be NULL: cleared); ?9
  // the same of onset_date (?8).
  auto stmt = db.prepare(
      "UPDATE patients SET display_name = coalesce(?1, display_name), "
      "birth_year = CASE WHEN ?3 THEN ?2 ELSE birth_year END, "
      "affected_side = coalesce(?4, affected_side), notes = coalesce(?5, notes), "
      "diagnosis = coalesce(?7, diagnosis), onset_date = CASE WHEN ?9 THEN ?8 ELSE onset_date END, "
      "dominant_hand = coalesce(?10, dominant_hand) WHERE id = ?6");
  if (!stmt) return stmt.error();
  stmt->bind_optional_text(1, update.display_name);
  if (update.birth_year && *update.birth_year) {
    stmt->bind_int64(2, **update.birth_year);
  } else {
    stmt->bind_null(2);
  }
  stmt->bind_bool(3, update.birth_year.has_value());
  stmt->bind_optional_text(4, update.affected_side);
  stmt->bind_optional_text(5, update.notes);
  stmt->bind_int64(6, id);
  stmt->bind_optional_text(7, update.diagnosis);
  stmt->bind_optional_text(8, update.onset_date ? *update.onset_date : std::nullopt);
  stmt->bind_bool(9, update.onset_date.has_value());
  stmt->bind_optional_text(10, update.dominant_hand);
  auto status = stmt->run();
  if (!status) return status.error();
  if (db.changes() == 0) return not_found("patient", id, "id");
  return get_patient(id);
}

Result<PatientRecord> Store::set_patient_disabled(std::int64_t id, bool disabled) {
  auto& db = database_.connection();
  auto stmt = db.prepare(disabled ? "UPDATE patients SET disabled_at = coalesce(disabled_at, ?2) "
                                    "WHERE id = ?1"
                                  : "UPDATE patients SET disabled_at = NULL WHERE id = ?1");
  if (!stmt) return stmt.error();
  stmt->bind_int64(1, id);
  if (disabled) stmt->bind_text(2, utc_now_iso8601());
  auto status = stmt->run();
  if (!status) return status.error();
  if (db.changes() == 0) return not_found("patient", id, "id");
  return get_patient(id);
}

// ---- saved plans ------------------------------------------------------------------------

Result<PlanRecord> Store::create_plan(const NewPlan& plan) {
  auto& db = database_.connection();
  auto stmt = db.prepare(
      "INSERT INTO plans (patient_id, name, spec_json, created_at) VALUES (?1, ?2, ?3, ?4)");
  if (!stmt) return stmt.error();
  PlanRecord record;
  record.patient_id = plan.patient_id;
  record.name = plan.name;
  record.spec_json = plan.spec_json;
  record.created_at = utc_now_iso8601();
  stmt->bind_int64(1, record.patient_id);
  stmt->bind_text(2, plan.name);
  stmt->bind_text(3, record.spec_json);
  stmt->bind_text(4, record.created_at);
  auto status = stmt->run();
  if (!status) {
    if (status.error().code == engine::ErrorCode::db_foreign_key)
      return not_found("patient", plan.patient_id, "patient_id");
    return status.error();
  }
  record.id = db.last_insert_rowid();
  return record;
}

Result<PlanRecord> Store::get_plan(std::int64_t id) {
  return read_by_id<PlanRecord>(
      database_.connection(), std::string(kPlanColumns) + " WHERE id = ?1", id, "plan", read_plan);
}

Result<std::vector<PlanRecord>> Store::list_plans(std::int64_t patient_id) {
  // Newest first by id (plans_by_patient ends in the rowid: no sort).
  return rows_of_patient<PlanRecord>(
      database_.connection(),
      std::string(kPlanColumns) + " WHERE patient_id = ?1 AND name IS NOT NULL ORDER BY id DESC",
      patient_id, [](const Statement& s) -> Result<PlanRecord> { return read_plan(s); });
}

// ---- sessions ---------------------------------------------------------------------------

Result<SessionRecord> Store::create_session(const NewSession& session) {
  if (!one_of(kPacings, session.pacing)) {
    return engine::invalid("pacing", "pacing must be \"realtime\" or \"fast\"");
  }
  if (session.trials_total < 0) return engine::invalid("trials_total", "trials_total must be >= 0");
  if (session.duration_s && !(*session.duration_s >= 0.0))
    return engine::invalid("duration_s", "duration_s must be a number >= 0");
  auto& db = database_.connection();
  auto tx = Transaction::begin(db);
  if (!tx) return tx.error();
  const std::string now = utc_now_iso8601();

  std::int64_t plan_id = 0;
  Status status = engine::Ok{};
  if (session.plan_id) {
    // A stored plan, of this patient.
    auto owner = db.prepare("SELECT 1 FROM plans WHERE id = ?1 AND patient_id = ?2");
    if (!owner) return owner.error();
    owner->bind_int64(1, *session.plan_id);
    owner->bind_int64(2, session.patient_id);
    auto row = owner->step();
    if (!row) return row.error();
    if (!*row) {
      return Error{engine::ErrorCode::not_found,
                   "plan " + std::to_string(*session.plan_id) + " does not exist for patient " +
                       std::to_string(session.patient_id),
                   "plan_id"};
    }
    plan_id = *session.plan_id;
  } else {
    auto plan =
        db.prepare("INSERT INTO plans (patient_id, spec_json, created_at) VALUES (?1, ?2, ?3)");
    if (!plan) return plan.error();
    plan->bind_int64(1, session.patient_id);
    plan->bind_text(2, session.plan_json);
    plan->bind_text(3, now);
    status = plan->run();
    if (!status) {
      if (status.error().code == engine::ErrorCode::db_foreign_key) {
        return not_found("patient", session.patient_id, "patient_id");
      }
      return status.error();
    }
    plan_id = db.last_insert_rowid();
  }

  auto insert = db.prepare(
      "INSERT INTO sessions (patient_id, plan_id, patient_model_json, pacing, state, created_at, "
      "trials_total, duration_s, created_by) VALUES (?1, ?2, ?3, ?4, 'created', ?5, ?6, ?7, ?8)");
  if (!insert) return insert.error();
  insert->bind_int64(1, session.patient_id);
  insert->bind_int64(2, plan_id);
  insert->bind_text(3, session.patient_model_json);
  insert->bind_text(4, session.pacing);
  insert->bind_text(5, now);
  insert->bind_int64(6, session.trials_total);
  insert->bind_optional_double(7, session.duration_s);
  insert->bind_optional_int64(8, session.created_by);
  status = insert->run();
  if (!status) {
    if (status.error().code == engine::ErrorCode::db_foreign_key) {
      return not_found("patient", session.patient_id, "patient_id");
    }
    return status.error();
  }
  const std::int64_t session_id = db.last_insert_rowid();
  status = tx->commit();
  if (!status) return status.error();
  return get_session(session_id);
}

Result<SessionRecord> Store::get_session(std::int64_t id) {
  return read_by_id<SessionRecord>(database_.connection(),
                                   std::string(kSessionColumns) + " WHERE s.id = ?1", id, "session",
                                   read_session);
}

Result<std::vector<SessionRecord>> Store::list_sessions_for_patient(std::int64_t patient_id) {
  return rows_of_patient<SessionRecord>(
      database_.connection(),
      std::string(kSessionColumns) +
          " WHERE s.patient_id = ?1 ORDER BY s.created_at DESC, s.id DESC",
      patient_id, read_session);
}

Result<std::vector<PlanRecord>> Store::plans_missing_session_durations(std::int64_t after_id,
                                                                       int limit) {
  auto& db = database_.connection();
  // The subquery reads only the partial index sessions_without_duration.
  auto stmt = db.prepare(std::string(kPlanColumns) +
                         " WHERE id > ?1 AND id IN (SELECT plan_id FROM sessions WHERE duration_s "
                         "IS NULL) ORDER BY id LIMIT ?2");
  if (!stmt) return stmt.error();
  stmt->bind_int64(1, after_id);
  stmt->bind_int64(2, limit);
  return collect<PlanRecord>(*stmt,
                             [](const Statement& s) -> Result<PlanRecord> { return read_plan(s); });
}

Result<std::int64_t> Store::fill_session_durations(
    const std::vector<std::pair<std::int64_t, double>>& plan_durations) {
  auto& db = database_.connection();
  auto tx = Transaction::begin(db);
  if (!tx) return tx.error();
  auto stmt =
      db.prepare("UPDATE sessions SET duration_s = ?2 WHERE plan_id = ?1 AND duration_s IS NULL");
  if (!stmt) return stmt.error();
  std::int64_t filled = 0;
  for (const auto& [plan_id, duration_s] : plan_durations) {
    stmt->bind_int64(1, plan_id);
    stmt->bind_double(2, duration_s);
    if (auto status = stmt->run(); !status) return status.error();
    filled += db.changes();
  }
  if (auto status = tx->commit(); !status) return status.error();
  return filled;
}

Status Store::set_session_state(std::int64_t id, SessionState state,
                                const SessionStateUpdate& update) {
  auto& db = database_.connection();
  auto stmt = db.prepare(
      "UPDATE sessions SET state = ?2, started_at = coalesce(?3, started_at), "
      "ended_at = coalesce(?4, ended_at), end_t_s = coalesce(?5, end_t_s), "
      "deadline_misses = coalesce(?6, deadline_misses), active_s = coalesce(?7, active_s) "
      "WHERE id = ?1");
  if (!stmt) return stmt.error();
  stmt->bind_int64(1, id);
  stmt->bind_text(2, engine::to_string(state));
  stmt->bind_optional_text(3, update.started_at);
  stmt->bind_optional_text(4, update.ended_at);
  stmt->bind_optional_double(5, update.end_t_s);
  if (update.deadline_misses) {
    stmt->bind_int64(6, *update.deadline_misses);
  } else {
    stmt->bind_null(6);
  }
  stmt->bind_optional_double(7, update.active_s);
  auto status = stmt->run();
  if (!status) return status;
  if (db.changes() == 0) return not_found("session", id, "id");
  return engine::Ok{};
}

Result<SessionRecord> Store::set_session_notes(std::int64_t id, const std::string& notes) {
  auto& db = database_.connection();
  auto stmt = db.prepare("UPDATE sessions SET notes = ?2 WHERE id = ?1");
  if (!stmt) return stmt.error();
  stmt->bind_int64(1, id);
  stmt->bind_text(2, notes);
  if (auto status = stmt->run(); !status) return status.error();
  if (db.changes() == 0) return not_found("session", id, "id");
  return get_session(id);
}

// ---- trials and events ------------------------------------------------------------------

Status Store::set_trial_metrics(std::int64_t session_id, std::int32_t index,
                                const std::string& metrics_json, int analysis_version) {
  auto& db = database_.connection();
  auto stmt = db.prepare(
      "UPDATE trials SET metrics_json = ?3, analysis_version = ?4 "
      "WHERE session_id = ?1 AND idx = ?2");
  if (!stmt) return stmt.error();
  stmt->bind_int64(1, session_id);
  stmt->bind_int64(2, index);
  stmt->bind_text(3, metrics_json);
  stmt->bind_int64(4, analysis_version);
  auto status = stmt->run();
  if (!status) return status;
  if (db.changes() == 0) {
    return Error{engine::ErrorCode::not_found,
                 "trial " + std::to_string(index) + " of session " + std::to_string(session_id) +
                     " does not exist",
                 "index"};
  }
  return engine::Ok{};
}

Result<std::vector<TrialRow>> Store::list_trials(std::int64_t session_id) {
  auto& db = database_.connection();
  auto tx = Transaction::begin(db, Transaction::Mode::deferred);
  if (!tx) return tx.error();
  if (auto known = require_session(db, session_id); !known) return known.error();
  auto stmt = db.prepare(trial_select_sql() + "WHERE session_id = ?1 ORDER BY idx");
  if (!stmt) return stmt.error();
  stmt->bind_int64(1, session_id);
  return collect<TrialRow>(*stmt, read_trial);
}

Result<std::vector<EventRow>> Store::list_events(std::int64_t session_id) {
  auto& db = database_.connection();
  auto tx = Transaction::begin(db, Transaction::Mode::deferred);
  if (!tx) return tx.error();
  if (auto known = require_session(db, session_id); !known) return known.error();
  auto stmt = db.prepare(
      "SELECT e.id, e.session_id, e.t_s, e.kind, e.state, e.value, e.created_at, u.username "
      "FROM events e LEFT JOIN users u ON u.id = e.by_user_id "
      "WHERE e.session_id = ?1 ORDER BY e.id");
  if (!stmt) return stmt.error();
  stmt->bind_int64(1, session_id);
  return collect<EventRow>(*stmt, [](const Statement& s) -> Result<EventRow> {
    EventRow row;
    row.id = s.column_int64(0);
    row.session_id = s.column_int64(1);
    row.t_s = s.column_double(2);
    const std::string kind = s.column_text(3);
    const auto parsed_kind = engine::session_event_kind_from_string(kind);
    if (!parsed_kind) {
      return corrupt_row("event " + std::to_string(row.id) + " has an unknown kind '" + kind + "'");
    }
    row.kind = *parsed_kind;
    if (auto state = s.column_optional_text(4)) {
      const auto parsed_state = engine::session_state_from_string(*state);
      if (!parsed_state) {
        return corrupt_row("event " + std::to_string(row.id) + " has an unknown state '" + *state +
                           "'");
      }
      row.state = *parsed_state;
    }
    row.value = s.column_double(5);
    row.created_at = s.column_text(6);
    row.by_username = s.column_optional_text(7);
    return row;
  });
}

// ---- telemetry --------------------------------------------------------------------------

namespace {

// Delivers the rows of `stmt` (seq, sample_count, data); the last seq delivered, or -1.
Result<std::int64_t> deliver_blocks(Statement& stmt, std::int64_t session_id,
                                    const std::function<void(const engine::Sample&)>& visit) {
  std::int64_t last = -1;
  for (;;) {
    auto row = stmt.step();
    if (!row) return row.error();
    if (!*row) return last;
    const std::int64_t seq = stmt.column_int64(0);
    const auto blob = stmt.column_blob(2);
    auto count = packed_sample_count(blob);
    if (count && static_cast<std::int64_t>(*count) != stmt.column_int64(1)) {
      count = Error{engine::ErrorCode::telemetry_corrupt,
                    "holds " + std::to_string(*count) + " samples, the row says " +
                        std::to_string(stmt.column_int64(1)),
                    ""};
    }
    Status delivered = count ? for_each_packed_sample(blob, visit) : Status(count.error());
    if (!delivered) {
      Error error = delivered.error();
      error.message = "session " + std::to_string(session_id) + ", telemetry block " +
                      std::to_string(seq) + ": " + error.message;
      return error;
    }
    last = seq;
  }
}

}  // namespace

Status Store::for_each_sample(std::int64_t session_id,
                              const std::function<void(const engine::Sample&)>& visit) {
  // One page of every block: a single read transaction, a consistent snapshot.
  auto last = for_each_sample_after(session_id, -1, std::numeric_limits<int>::max(), visit);
  if (!last) return last.error();
  return engine::Ok{};
}

Result<std::optional<std::int64_t>> Store::for_each_sample_after(
    std::int64_t session_id, std::int64_t after_seq, int max_blocks,
    const std::function<void(const engine::Sample&)>& visit) {
  auto& db = database_.connection();
  auto tx = Transaction::begin(db, Transaction::Mode::deferred);
  if (!tx) return tx.error();
  if (auto known = require_session(db, session_id); !known) return known.error();
  auto stmt = db.prepare(
      "SELECT seq, sample_count, data FROM telemetry WHERE session_id = ?1 AND seq > ?2 "
      "ORDER BY seq LIMIT ?3");
  if (!stmt) return stmt.error();
  stmt->bind_int64(1, session_id);
  stmt->bind_int64(2, after_seq);
  stmt->bind_int64(3, max_blocks);
  auto last = deliver_blocks(*stmt, session_id, visit);
  if (!last) return last.error();
  if (*last < 0) return std::optional<std::int64_t>{};
  return std::optional<std::int64_t>{*last};
}

Status Store::for_each_sample_between(std::int64_t session_id, double from_s, double to_s,
                                      const std::function<void(const engine::Sample&)>& visit) {
  auto& db = database_.connection();
  auto tx = Transaction::begin(db, Transaction::Mode::deferred);
  if (!tx) return tx.error();
  if (auto known = require_session(db, session_id); !known) return known.error();
  // The block starting last at or before `t` (telemetry_by_time), or nullopt.
  const auto block_at = [&](double t) -> Result<std::optional<std::int64_t>> {
    auto stmt = db.prepare(
        "SELECT seq FROM telemetry WHERE session_id = ?1 AND t0_s <= ?2 "
        "ORDER BY t0_s DESC LIMIT 1");
    if (!stmt) return stmt.error();
    stmt->bind_int64(1, session_id);
    stmt->bind_double(2, t);
    auto row = stmt->step();
    if (!row) return row.error();
    if (!*row) return std::optional<std::int64_t>{};
    return std::optional<std::int64_t>{stmt->column_int64(0)};
  };
  auto first = block_at(from_s);
  if (!first) return first.error();
  auto last = block_at(to_s);
  if (!last) return last.error();
  if (!*last) return engine::Ok{};  // every block starts after to_s
  auto stmt = db.prepare(
      "SELECT seq, sample_count, data FROM telemetry WHERE session_id = ?1 AND seq BETWEEN ?2 "
      "AND ?3 ORDER BY seq");
  if (!stmt) return stmt.error();
  stmt->bind_int64(1, session_id);
  stmt->bind_int64(2, first->value_or(0));
  stmt->bind_int64(3, **last);
  auto delivered = deliver_blocks(*stmt, session_id, visit);
  if (!delivered) return delivered.error();
  return engine::Ok{};
}

Result<std::int64_t> Store::count_samples(std::int64_t session_id) {
  auto& db = database_.connection();
  auto tx = Transaction::begin(db, Transaction::Mode::deferred);
  if (!tx) return tx.error();
  if (auto known = require_session(db, session_id); !known) return known.error();
  auto stmt =
      db.prepare("SELECT coalesce(sum(sample_count), 0) FROM telemetry WHERE session_id = ?1");
  if (!stmt) return stmt.error();
  stmt->bind_int64(1, session_id);
  auto row = stmt->step();
  if (!row) return row.error();
  return stmt->column_int64(0);
}

Result<std::vector<std::pair<std::string, std::int64_t>>> Store::count_sessions_by_state() {
  auto stmt = database_.connection().prepare(
      "SELECT state, count(*) FROM sessions GROUP BY state ORDER BY state");
  if (!stmt) return stmt.error();
  std::vector<std::pair<std::string, std::int64_t>> counts;
  for (;;) {
    auto row = stmt->step();
    if (!row) return row.error();
    if (!*row) break;
    counts.emplace_back(stmt->column_text(0), stmt->column_int64(1));
  }
  return counts;
}

// ---- start-up recovery ------------------------------------------------------------------

Result<int> Store::mark_running_sessions_interrupted() {
  auto& db = database_.connection();
  auto tx = Transaction::begin(db);
  if (!tx) return tx.error();

  std::vector<std::int64_t> ids;
  {
    auto stmt = db.prepare("SELECT id FROM sessions WHERE state IN ('running', 'paused')");
    if (!stmt) return stmt.error();
    for (;;) {
      auto row = stmt->step();
      if (!row) return row.error();
      if (!*row) break;
      ids.push_back(stmt->column_int64(0));
    }
  }
  if (ids.empty()) return 0;

  const std::string now = utc_now_iso8601();
  auto update = db.prepare(
      "UPDATE sessions SET state = 'interrupted', ended_at = ?2, end_t_s = ?3 WHERE id = ?1");
  if (!update) return update.error();
  auto event = db.prepare(
      "INSERT INTO events (session_id, t_s, kind, state, value, created_at) "
      "VALUES (?1, ?2, ?3, 'interrupted', 0, ?4)");
  if (!event) return event.error();
  for (const std::int64_t id : ids) {
    auto end = last_session_time(db, id);
    if (!end) return end.error();
    update->bind_int64(1, id);
    update->bind_text(2, now);
    update->bind_double(3, *end);
    auto status = update->run();
    if (!status) return status.error();
    event->bind_int64(1, id);
    event->bind_double(2, *end);
    event->bind_text(3, engine::to_string(SessionEventKind::state_changed));
    event->bind_text(4, now);
    status = event->run();
    if (!status) return status.error();
  }
  auto status = tx->commit();
  if (!status) return status.error();
  return static_cast<int>(ids.size());
}

}  // namespace bead::db
