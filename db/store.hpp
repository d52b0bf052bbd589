#pragma once

// Reads and non-recording writes of the Bead database. A Store owns its own connection: give
// each thread (HTTP handler thread, exporter, CLI) its own Store; one Store must not be used by
// two threads at once. The recording path (samples, trials, events of a running session)
// goes through db/recording_writer.hpp instead.
//
// Every method returns a value or an Error (codes: "not_found" with `field` naming the id, plus
// the db_* codes of db/connection.hpp). Ids are SQLite rowids (> 0). Timestamps are UTC
// ISO-8601 strings (db/clock.hpp).

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "db/database.hpp"
#include "db/trial_row.hpp"
#include "engine/core/result.hpp"
#include "engine/therapy/sample.hpp"
#include "engine/therapy/session_state.hpp"

namespace bead::db {

struct NewPatient {
  std::string display_name;
  std::optional<int> birth_year;
  std::string affected_side = "unknown";  // "left" | "right" | "both" | "unknown"
  std::string notes;
  std::optional<std::int64_t> owner_id;  // users.id of the therapist; none: admins only
  std::string diagnosis;
  std::optional<std::string> onset_date;  // YYYY-MM-DD
  std::string dominant_hand = "unknown";  // "left" | "right" | "ambidextrous" | "unknown"
};

struct PatientRecord {
  std::int64_t id = 0;
  std::string display_name;
  std::optional<int> birth_year;
  std::string affected_side;
  std::string notes;
  std::string created_at;
  std::optional<std::int64_t> owner_id;
  std::optional<std::string> disabled_at;  // set while the patient is disabled
  std::string diagnosis;
  std::optional<std::string> onset_date;
  std::string dominant_hand;
};

// The fields of a patient to change (Store::update_patient); unset ones are kept.
struct PatientUpdate {
  std::optional<std::string> display_name;
  std::optional<std::optional<int>> birth_year;  // set to nullopt: cleared
  std::optional<std::string> affected_side;
  std::optional<std::string> notes;
  std::optional<std::string> diagnosis;
  std::optional<std::optional<std::string>> onset_date;  // set to nullopt: cleared
  std::optional<std::string> dominant_hand;

  bool empty() const {
    return !display_name && !birth_year && !affected_side && !notes && !diagnosis && !onset_date &&
           !dominant_hand;
  }
};

// Which patients Store::list_patients returns.
struct PatientFilter {
  std::optional<std::int64_t> owner_id;  // only this user's patients
  // A case-insensitive substring (SQLite LIKE: ASCII letters fold) of display_name or notes;
  // '%' and '_' are literal. Empty: every patient.
  std::string text;
  bool include_disabled = true;
};

// A plan saved under a name for a patient (Store::create_plan).
struct NewPlan {
  std::int64_t patient_id = 0;
  std::string name;
  std::string spec_json;  // the normalised plan
};

// A row of plans: a saved plan (named) or a session's own plan (unnamed).
struct PlanRecord {
  std::int64_t id = 0;
  std::int64_t patient_id = 0;
  std::optional<std::string> name;
  std::string spec_json;
  std::string created_at;
};

struct NewSession {
  std::int64_t patient_id = 0;
  std::string plan_json;  // the normalised plan, stored as plans.spec_json
  // A stored plan of the same patient to run instead (plan_json is then ignored): the session
  // refers to that row, nothing is copied.
  std::optional<std::int64_t> plan_id;
  std::string patient_model_json = "{}";
  std::string pacing = "realtime";  // "realtime" | "fast"
  int trials_total = 0;
  std::optional<double> duration_s;  // the plan's nominal duration (MovementSchedule::duration_s)
  std::optional<std::int64_t> created_by;  // users.id of the therapist who made it
};

struct SessionRecord {
  std::int64_t id = 0;
  std::int64_t patient_id = 0;
  std::int64_t plan_id = 0;
  std::optional<std::string> plan_name;  // set when the plan is a saved (named) one
  std::string plan_json;
  std::string patient_model_json;
  std::string pacing;
  engine::SessionState state = engine::SessionState::created;
  std::string created_at;
  std::optional<std::string> started_at;
  std::optional<std::string> ended_at;
  std::optional<double> end_t_s;  // session time at the end, once ended
  int trials_total = 0;
  int trials_completed = 0;  // stored trials with completed = true
  int deadline_misses = 0;
  // The plan's nominal duration, kept when the session was created; none for a session from
  // before schema version 5 that the server has not filled in (its plan refused by this build).
  std::optional<double> duration_s;
  // Who made it (none before schema version 6, or made without a user) and their username.
  std::optional<std::int64_t> created_by;
  std::optional<std::string> created_by_username;
  // Session time while running, pauses left out; set when it ended (none before version 6).
  std::optional<double> active_s;
  std::string notes;
  // Of its stored movement trials (returns to the start left out): how many ran, how many
  // reached their target (or caught the ball), and the mean robot share of the work over
  // those analysed (none when no trial has it).
  int reaches_done = 0;
  int reaches_reached = 0;
  std::optional<double> mean_assistance_ratio;
};

// Optional columns set together with a state by Store::set_session_state; unset ones are kept.
struct SessionStateUpdate {
  std::optional<std::string> started_at;
  std::optional<std::string> ended_at;
  std::optional<double> end_t_s;
  std::optional<int> deadline_misses;
  std::optional<double> active_s;
};

// A dated clinical scale score of a patient (Store::add_clinical_score). Which scales, joints
// and values are allowed is the server's to check (server/json/clinical_scales.hpp).
struct NewClinicalScore {
  std::int64_t patient_id = 0;
  std::string scale;
  std::string assessed_on;          // YYYY-MM-DD
  std::optional<std::string> part;  // the muscle group or hand, for scales scored by part
  double score = 0.0;
  std::string notes;
  std::optional<std::int64_t> recorded_by;  // users.id
};

struct ClinicalScoreRecord {
  std::int64_t id = 0;
  std::int64_t patient_id = 0;
  std::string scale;
  std::string assessed_on;
  std::optional<std::string> part;  // the muscle group or hand, for scales scored by part
  double score = 0.0;
  std::string notes;
  std::optional<std::int64_t> recorded_by;
  std::optional<std::string> recorded_by_username;
  std::string created_at;
};

struct NewReachCalibration {
  std::int64_t patient_id = 0;
  std::optional<std::int64_t> session_id;  // the session recorded; none: points given
  std::string workspace_json;
  std::string points_json;
  std::int64_t point_count = 0;
  std::string notes;
  std::optional<std::int64_t> recorded_by;  // users.id
};

struct ReachCalibrationRecord {
  std::int64_t id = 0;
  std::int64_t patient_id = 0;
  std::optional<std::int64_t> session_id;
  std::string workspace_json;
  std::string points_json;
  std::int64_t point_count = 0;
  std::string notes;
  std::optional<std::int64_t> recorded_by;
  std::optional<std::string> recorded_by_username;
  std::string created_at;
};

struct NewExercisePreset {
  std::string key;  // the preset across its versions
  std::string name;
  std::string goal;
  std::string purpose;
  std::string exercise_json;
  bool shipped = false;
  std::optional<std::int64_t> created_by;
};

struct ExercisePresetRecord {
  std::int64_t id = 0;
  std::string key;
  std::int64_t version = 0;
  std::string name;
  std::string goal;
  std::string purpose;
  std::string exercise_json;
  bool shipped = false;
  std::optional<std::int64_t> created_by;
  std::optional<std::string> created_by_username;
  std::string created_at;
};

struct EventRow {
  std::int64_t id = 0;
  std::int64_t session_id = 0;
  double t_s = 0.0;
  engine::SessionEventKind kind = engine::SessionEventKind::state_changed;
  std::optional<engine::SessionState> state;  // set for state_changed only
  double value = 0.0;
  std::string created_at;
  std::optional<std::string> by_username;  // who asked for it (assistance_changed)
};

class Store {
 public:
  // Opens (and migrates) the database at `path` with a connection of its own.
  static engine::Result<Store> open(const std::string& path, const OpenOptions& options = {});
  explicit Store(Database database) : database_(std::move(database)) {}

  Store(Store&&) noexcept = default;
  Store& operator=(Store&&) noexcept = default;

  // Patients. list_patients: newest first, those the filter lets through (by default all).
  engine::Result<PatientRecord> create_patient(const NewPatient& patient);
  engine::Result<PatientRecord> get_patient(std::int64_t id);
  engine::Result<std::vector<PatientRecord>> list_patients(const PatientFilter& filter = {});
  // Changes the given fields; "not_found" (field "id") for an unknown patient.
  engine::Result<PatientRecord> update_patient(std::int64_t id, const PatientUpdate& update);
  // Disabling stamps disabled_at with the current time (a disabled patient keeps the first
  // stamp); enabling clears it. "not_found" (field "id") for an unknown patient.
  engine::Result<PatientRecord> set_patient_disabled(std::int64_t id, bool disabled);

  // Saved plans. create_plan: "not_found" (field "patient_id") for an unknown patient;
  // get_plan: any plans row, "not_found" (field "id"); list_plans: the patient's named plans,
  // newest first, "not_found" (field "patient_id") for an unknown patient.
  engine::Result<PlanRecord> create_plan(const NewPlan& plan);
  engine::Result<PlanRecord> get_plan(std::int64_t id);
  engine::Result<std::vector<PlanRecord>> list_plans(std::int64_t patient_id);

  // Sessions. create_session inserts the plan row and the session row (state "created") in one
  // transaction; an unknown patient is "not_found" (field "patient_id") and inserts nothing.
  // With NewSession::plan_id it inserts only the session, referring to that plan; a plan that
  // does not exist or belongs to another patient is "not_found" (field "plan_id").
  engine::Result<SessionRecord> create_session(const NewSession& session);
  engine::Result<SessionRecord> get_session(std::int64_t id);
  // Newest first; "not_found" when the patient does not exist.
  engine::Result<std::vector<SessionRecord>> list_sessions_for_patient(std::int64_t patient_id);

  // Sessions stored before schema version 5 have no duration_s. The plans such sessions run, in
  // id order, at most `limit` of them with an id above `after_id` (start with 0); and, in one
  // transaction, each plan's duration given to every session of it that has none (pairs of
  // plan id and duration). fill_session_durations returns how many sessions it gave one.
  engine::Result<std::vector<PlanRecord>> plans_missing_session_durations(std::int64_t after_id,
                                                                          int limit);
  engine::Result<std::int64_t> fill_session_durations(
      const std::vector<std::pair<std::int64_t, double>>& plan_durations);

  // Sets the state (and the given optional columns) of a session, for state changes made
  // outside the recording path. Records no event and does not check the transition.
  engine::Status set_session_state(std::int64_t id, engine::SessionState state,
                                   const SessionStateUpdate& update = {});
  // The therapist's notes on a session (replaced); "not_found" for an unknown session.
  engine::Result<SessionRecord> set_session_notes(std::int64_t id, const std::string& notes);

  // Clinical scale scores (db/clinical_scores.cpp). add: "not_found" (field patient_id) for an
  // unknown patient. list: by assessed_on, then in the order entered; "not_found" for an
  // unknown patient. delete: "not_found" (field score_id) unless the score is the patient's.
  engine::Result<ClinicalScoreRecord> add_clinical_score(const NewClinicalScore& score);
  engine::Result<std::vector<ClinicalScoreRecord>> list_clinical_scores(std::int64_t patient_id);
  engine::Status delete_clinical_score(std::int64_t patient_id, std::int64_t score_id);

  // Reach calibrations (db/reach_calibrations.cpp). add: "not_found" (field patient_id) for an
  // unknown patient. list: oldest first; "not_found" for an unknown patient. latest: none when
  // the patient has no calibration.
  engine::Result<ReachCalibrationRecord> add_reach_calibration(const NewReachCalibration& c);
  engine::Result<std::vector<ReachCalibrationRecord>> list_reach_calibrations(
      std::int64_t patient_id);
  engine::Result<std::optional<ReachCalibrationRecord>> latest_reach_calibration(
      std::int64_t patient_id);

  // Exercise presets (db/exercise_presets.cpp). add: the next version of its key (1 for a new
  // key), in one transaction. add_shipped: a shipped version unless that key and version is
  // stored already (false then). list: the newest version of each key, shipped ones and those
  // `created_by` made (every one when none is given), by goal and name. get: "not_found".
  engine::Result<ExercisePresetRecord> add_exercise_preset(const NewExercisePreset& p);
  engine::Result<bool> add_shipped_exercise_preset(const NewExercisePreset& p,
                                                   std::int64_t version);
  engine::Result<std::vector<ExercisePresetRecord>> list_exercise_presets(
      std::optional<std::int64_t> created_by);
  engine::Result<ExercisePresetRecord> get_exercise_preset(std::int64_t id);

  // Stores analysis results for one trial ("not_found" when the trial does not exist).
  engine::Status set_trial_metrics(std::int64_t session_id, std::int32_t index,
                                   const std::string& metrics_json, int analysis_version);

  // Trials in index order, events in insertion order; "not_found" for an unknown session.
  engine::Result<std::vector<TrialRow>> list_trials(std::int64_t session_id);
  engine::Result<std::vector<EventRow>> list_events(std::int64_t session_id);

  // Calls `visit` for every stored sample of the session in time (seq) order, one telemetry
  // block in memory at a time, inside one read transaction (a consistent snapshot while the
  // writer keeps appending). "not_found" for an unknown session; "telemetry_corrupt" when a
  // block cannot be decoded (the samples before it have been delivered).
  engine::Status for_each_sample(std::int64_t session_id,
                                 const std::function<void(const engine::Sample&)>& visit);
  // One page of the above for exports that must not hold a read transaction for long: the
  // samples of at most `max_blocks` blocks with seq > after_seq (start with -1), in order.
  // Returns the last seq delivered (pass it back for the next page), nullopt when none is left.
  engine::Result<std::optional<std::int64_t>> for_each_sample_after(
      std::int64_t session_id, std::int64_t after_seq, int max_blocks,
      const std::function<void(const engine::Sample&)>& visit);
  // The samples of the blocks that can hold samples with from_s <= t_s <= to_s (from the last
  // block that starts at or before from_s to the last that starts at or before to_s), in order,
  // in one read transaction; the visitor sees a few samples either side. For one trial of a
  // long session without reading the rest. "not_found" for an unknown session.
  engine::Status for_each_sample_between(std::int64_t session_id, double from_s, double to_s,
                                         const std::function<void(const engine::Sample&)>& visit);
  // The number of stored samples of a session (sum of the blocks' sample_count).
  engine::Result<std::int64_t> count_samples(std::int64_t session_id);

  // How many sessions the database holds in each state (states without any left out).
  engine::Result<std::vector<std::pair<std::string, std::int64_t>>> count_sessions_by_state();

  // At start-up: every session in running or paused becomes interrupted, with ended_at = now,
  // end_t_s = the time of its last stored sample (0 when none) and a state_changed event at
  // that time. Returns how many sessions were marked. One transaction.
  engine::Result<int> mark_running_sessions_interrupted();

  Database& database() { return database_; }

 private:
  Database database_;
};

}  // namespace bead::db
