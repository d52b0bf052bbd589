#include "db/migrations.hpp"

#include <string>

#include "db/transaction.hpp"

namespace bead::db {

using engine::Error;
using engine::Result;
using engine::Status;

namespace {

// Timestamps: TEXT, UTC ISO-8601 with 'Z' (db/clock.hpp). Times within a session (t_s, start_s,
// t0_s, ...) are REAL seconds of session time. Booleans are INTEGER 0/1.
constexpr std::string_view kMigration1 = R"sql(
CREATE TABLE patients (
  id            INTEGER PRIMARY KEY,
  display_name  TEXT NOT NULL,
  birth_year    INTEGER,
  affected_side TEXT NOT NULL DEFAULT 'unknown'
                CHECK (affected_side IN ('left', 'right', 'both', 'unknown')),
  notes         TEXT NOT NULL DEFAULT '',
  created_at    TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%SZ', 'now'))
) STRICT;

CREATE TABLE plans (
  id          INTEGER PRIMARY KEY,
  patient_id  INTEGER NOT NULL REFERENCES patients (id),
  spec_json   TEXT NOT NULL,
  created_at  TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%SZ', 'now'))
) STRICT;
CREATE INDEX plans_by_patient ON plans (patient_id);

CREATE TABLE sessions (
  id                 INTEGER PRIMARY KEY,
  patient_id         INTEGER NOT NULL REFERENCES patients (id),
  plan_id            INTEGER NOT NULL REFERENCES plans (id),
  patient_model_json TEXT NOT NULL DEFAULT '{}',
  pacing             TEXT NOT NULL CHECK (pacing IN ('realtime', 'fast')),
  state              TEXT NOT NULL DEFAULT 'created'
                     CHECK (state IN ('created', 'running', 'paused', 'completed', 'stopped',
                                      'aborted', 'interrupted')),
  created_at         TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%SZ', 'now')),
  started_at         TEXT,
  ended_at           TEXT,
  end_t_s            REAL,
  trials_total       INTEGER NOT NULL DEFAULT 0 CHECK (trials_total >= 0),
  deadline_misses    INTEGER NOT NULL DEFAULT 0 CHECK (deadline_misses >= 0)
) STRICT;
-- list_sessions_for_patient (newest first); the rowid is implicitly the last index column.
CREATE INDEX sessions_by_patient ON sessions (patient_id, created_at);
CREATE INDEX sessions_by_plan ON sessions (plan_id);
-- mark_running_sessions_interrupted at start-up.
CREATE INDEX sessions_by_state ON sessions (state);

CREATE TABLE trials (
  session_id          INTEGER NOT NULL REFERENCES sessions (id) ON DELETE CASCADE,
  idx                 INTEGER NOT NULL,
  exercise_index      INTEGER NOT NULL,
  repetition          INTEGER NOT NULL,
  is_return           INTEGER NOT NULL CHECK (is_return IN (0, 1)),
  from_x              REAL NOT NULL,
  from_y              REAL NOT NULL,
  from_z              REAL NOT NULL,
  target_x            REAL NOT NULL,
  target_y            REAL NOT NULL,
  target_z            REAL NOT NULL,
  start_s             REAL NOT NULL,
  end_s               REAL NOT NULL,
  planned_duration_s  REAL NOT NULL,
  movement_time_s     REAL NOT NULL,
  rms_hand_bead_m     REAL NOT NULL,
  max_hand_bead_m     REAL NOT NULL,
  endpoint_error_m    REAL NOT NULL,
  peak_speed_m_per_s  REAL NOT NULL,
  completed           INTEGER NOT NULL CHECK (completed IN (0, 1)),
  metrics_json        TEXT NOT NULL DEFAULT '{}',
  analysis_version    INTEGER NOT NULL DEFAULT 0,  -- 0: no analysis stored yet
  PRIMARY KEY (session_id, idx)
) STRICT;

-- One row per block (~100 ms) of samples packed by db/telemetry_codec; seq counts blocks
-- from 0 per session, in time order.
CREATE TABLE telemetry (
  session_id    INTEGER NOT NULL REFERENCES sessions (id) ON DELETE CASCADE,
  seq           INTEGER NOT NULL,
  t0_s          REAL NOT NULL,     -- t_s of the block's first sample
  sample_count  INTEGER NOT NULL CHECK (sample_count > 0),
  data          BLOB NOT NULL,
  PRIMARY KEY (session_id, seq)
) STRICT;

CREATE TABLE events (
  id          INTEGER PRIMARY KEY,
  session_id  INTEGER NOT NULL REFERENCES sessions (id) ON DELETE CASCADE,
  t_s         REAL NOT NULL,
  kind        TEXT NOT NULL,       -- engine::to_string(SessionEventKind)
  state       TEXT                 -- the new state, for state_changed; NULL otherwise
              CHECK (state IS NULL OR state IN ('created', 'running', 'paused', 'completed',
                                                'stopped', 'aborted', 'interrupted')),
  value       REAL NOT NULL DEFAULT 0,
  created_at  TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%SZ', 'now'))
) STRICT;
-- list_events: by session, in id order (the rowid is implicitly the last index column).
CREATE INDEX events_by_session ON events (session_id);

PRAGMA application_id = 1113940324;  -- kBeadApplicationId, "Bead"
)sql";

// Trials of every exercise kind and therapy mode: how each ended and what the patient chose.
constexpr std::string_view kMigration2 = R"sql(
ALTER TABLE trials ADD COLUMN kind TEXT NOT NULL DEFAULT 'point_to_point'
  CHECK (kind IN ('point_to_point', 'up_and_over', 'superposition', 'fork', 'intercept'));
ALTER TABLE trials ADD COLUMN mode TEXT NOT NULL DEFAULT 'passive'
  CHECK (mode IN ('passive', 'active_assisted', 'active'));
-- Trials stored before this version were passive reaches: reached unless the session ended.
ALTER TABLE trials ADD COLUMN outcome TEXT NOT NULL DEFAULT 'reached'
  CHECK (outcome IN ('reached', 'timed_out', 'caught', 'missed', 'aborted'));
UPDATE trials SET outcome = 'aborted' WHERE completed = 0;
ALTER TABLE trials ADD COLUMN selected_target INTEGER NOT NULL DEFAULT 0;
ALTER TABLE trials ADD COLUMN intended_target INTEGER NOT NULL DEFAULT -1;
ALTER TABLE trials ADD COLUMN robot_initiated INTEGER NOT NULL DEFAULT 0
  CHECK (robot_initiated IN (0, 1));
ALTER TABLE trials ADD COLUMN initiation_s REAL NOT NULL DEFAULT 0;
ALTER TABLE trials ADD COLUMN stalls INTEGER NOT NULL DEFAULT 0 CHECK (stalls >= 0);
ALTER TABLE trials ADD COLUMN assist_impulse_ns REAL NOT NULL DEFAULT 0;
)sql";

// Accounts (issue 8): users, their login tokens and the audit log; patients gain an owner.
// Usernames, roles and passwords are checked by db/accounts.cpp before they reach the table;
// the CHECKs here are the last line. Tokens are stored only as the SHA-256 of the secret the
// client holds. The audit log is append-only: its triggers refuse every UPDATE and DELETE.
constexpr std::string_view kMigration3 = R"sql(
CREATE TABLE users (
  id                   INTEGER PRIMARY KEY,
  username             TEXT NOT NULL UNIQUE CHECK (length(username) BETWEEN 1 AND 64),
  role                 TEXT NOT NULL CHECK (role IN ('admin', 'therapist')),
  password_hash        TEXT NOT NULL CHECK (password_hash LIKE '$argon2id$%'),
  disabled             INTEGER NOT NULL DEFAULT 0 CHECK (disabled IN (0, 1)),
  created_at           TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%SZ', 'now')),
  password_changed_at  TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%SZ', 'now'))
) STRICT;

-- A token is valid while revoked_at is NULL, the user is enabled, and both expiries (last use
-- + idle, creation + absolute; the policy is the server's, db/accounts.hpp TokenPolicy) are
-- ahead.
CREATE TABLE auth_tokens (
  token_hash    TEXT NOT NULL PRIMARY KEY CHECK (length(token_hash) = 64),  -- SHA-256, hex
  user_id       INTEGER NOT NULL REFERENCES users (id),
  created_at    TEXT NOT NULL,
  last_used_at  TEXT NOT NULL,
  revoked_at    TEXT
) STRICT, WITHOUT ROWID;
-- Revoking every token of a user (password change, disabling, purging expired ones).
CREATE INDEX auth_tokens_by_user ON auth_tokens (user_id);

-- Newest first by id (the rowid: no index needed). user_id is NULL when no known user acted
-- (e.g. a failed login with an unknown username, which is kept in username as given).
CREATE TABLE audit_log (
  id              INTEGER PRIMARY KEY,
  at              TEXT NOT NULL,
  user_id         INTEGER REFERENCES users (id),
  username        TEXT NOT NULL DEFAULT '',
  action          TEXT NOT NULL CHECK (action <> ''),
  resource        TEXT NOT NULL DEFAULT '',
  remote_address  TEXT NOT NULL DEFAULT '',
  status          INTEGER NOT NULL DEFAULT 0
) STRICT;
CREATE INDEX audit_log_by_user ON audit_log (user_id);
CREATE TRIGGER audit_log_no_update BEFORE UPDATE ON audit_log
BEGIN
  SELECT RAISE(ABORT, 'audit_log is append-only');
END;
CREATE TRIGGER audit_log_no_delete BEFORE DELETE ON audit_log
BEGIN
  SELECT RAISE(ABORT, 'audit_log is append-only');
END;

-- The therapist a patient belongs to; NULL for patients created before accounts existed
-- (only admins see those).
ALTER TABLE patients ADD COLUMN owner_id INTEGER REFERENCES users (id);
CREATE INDEX patients_by_owner ON patients (owner_id);
)sql";

// The dashboard's clinical workflow (issue 9): a patient can be disabled (kept with every record,
// hidden from the patient list by default, no new sessions) and a plan can be saved under a name
// for the patient and reused by later sessions. A session's own plan, given inline, stays unnamed
// (NULL); only named plans are listed as saved plans. The session review reads one trial's
// telemetry at a time, by time.
constexpr std::string_view kMigration4 = R"sql(
ALTER TABLE patients ADD COLUMN disabled_at TEXT;
ALTER TABLE plans ADD COLUMN name TEXT CHECK (name IS NULL OR length(name) BETWEEN 1 AND 100);
-- One trial's samples of a long session (Store::for_each_sample_between): its blocks by time.
CREATE INDEX telemetry_by_time ON telemetry (session_id, t0_s);
)sql";

// A session's row keeps its plan's nominal duration (MovementSchedule::duration_s, set when the
// session is created, like trials_total), so that lists of sessions show it without laying out
// any plan. NULL for sessions from before this version: the server fills those in once, plan
// by plan, when it opens the file (server/api/session_durations.hpp).
constexpr std::string_view kMigration5 = R"sql(
ALTER TABLE sessions ADD COLUMN duration_s REAL CHECK (duration_s IS NULL OR duration_s >= 0);
-- The sessions still without a duration, by plan (Store::plans_missing_session_durations):
-- empty once the server has filled them in.
CREATE INDEX sessions_without_duration ON sessions (plan_id) WHERE duration_s IS NULL;
)sql";

// The clinical record: what a therapist keeps of a patient besides the robot's
// figures, dated clinical scale scores (the scales and their ranges are the server's table,
// server/json/clinical_scales.hpp, so no CHECK repeats them here), and of each session who ran
// it, the time it actually ran (pauses left out) and the therapist's notes. Sessions from
// before this version have no created_by and no active_s (NULL: not known).
constexpr std::string_view kMigration6 = R"sql(
ALTER TABLE patients ADD COLUMN diagnosis TEXT NOT NULL DEFAULT '';
ALTER TABLE patients ADD COLUMN onset_date TEXT;  -- YYYY-MM-DD, the stroke's date
ALTER TABLE patients ADD COLUMN dominant_hand TEXT NOT NULL DEFAULT 'unknown'
  CHECK (dominant_hand IN ('left', 'right', 'ambidextrous', 'unknown'));
CREATE TABLE clinical_scores (
  id           INTEGER PRIMARY KEY,
  patient_id   INTEGER NOT NULL REFERENCES patients (id),
  scale        TEXT NOT NULL,
  assessed_on  TEXT NOT NULL,  -- YYYY-MM-DD
  part         TEXT,           -- what of the patient a per-part scale scored; NULL otherwise
  score        REAL NOT NULL,
  notes        TEXT NOT NULL DEFAULT '',
  recorded_by  INTEGER REFERENCES users (id),
  created_at   TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%SZ', 'now'))
) STRICT;
-- A patient's scores by date (Store::list_clinical_scores).
CREATE INDEX clinical_scores_by_patient ON clinical_scores (patient_id, assessed_on);
ALTER TABLE sessions ADD COLUMN created_by INTEGER REFERENCES users (id);
ALTER TABLE sessions ADD COLUMN active_s REAL CHECK (active_s IS NULL OR active_s >= 0);
ALTER TABLE sessions ADD COLUMN notes TEXT NOT NULL DEFAULT '';
)sql";

// Assist-as-needed: each trial keeps the assistance it ran with and why it changed from the
// exercise's trial before (engine/therapy/assist_as_needed.hpp). NULL assistance: a trial from
// before this version (it ran with its exercise's assistance, not kept per trial then). An
// event keeps who asked for it: the therapist who changed the assistance live.
constexpr std::string_view kMigration7 = R"sql(
ALTER TABLE trials ADD COLUMN assistance REAL
  CHECK (assistance IS NULL OR (assistance >= 0 AND assistance <= 1));
ALTER TABLE trials ADD COLUMN assistance_change TEXT NOT NULL DEFAULT 'none'
  CHECK (assistance_change IN ('none', 'lowered', 'raised', 'therapist'));
-- Who asked for an event (the therapist's change of assistance); NULL for the robot's own.
-- (No foreign key: an event is never refused, whatever the id; the join reads the name.)
ALTER TABLE events ADD COLUMN by_user_id INTEGER;
)sql";

// Fitting therapy to the patient: each reach calibration of a patient (history kept, the
// newest is what plans relative to the reach resolve against) and the exercise library's
// presets, versioned (a changed preset is a new version of its key; shipped ones are loaded
// from the server's data at start and never changed). Goals are the server's table
// (server/json/exercise_presets_json.hpp), so no CHECK repeats them here.
constexpr std::string_view kMigration8 = R"sql(
CREATE TABLE reach_calibrations (
  id              INTEGER PRIMARY KEY,
  patient_id      INTEGER NOT NULL REFERENCES patients (id),
  session_id      INTEGER REFERENCES sessions (id),  -- the session recorded; NULL: points given
  workspace_json  TEXT NOT NULL,  -- centre, axes, semi_axes_m
  points_json     TEXT NOT NULL,  -- the points it was fitted to, as kept for views
  point_count     INTEGER NOT NULL CHECK (point_count > 0),  -- the points fitted
  notes           TEXT NOT NULL DEFAULT '',
  recorded_by     INTEGER REFERENCES users (id),
  created_at      TEXT NOT NULL
) STRICT;
CREATE INDEX reach_calibrations_by_patient ON reach_calibrations (patient_id, id);
CREATE TABLE exercise_presets (
  id             INTEGER PRIMARY KEY,
  key            TEXT NOT NULL,
  version        INTEGER NOT NULL CHECK (version >= 1),
  name           TEXT NOT NULL,
  goal           TEXT NOT NULL,
  purpose        TEXT NOT NULL DEFAULT '',
  exercise_json  TEXT NOT NULL,
  shipped        INTEGER NOT NULL DEFAULT 0 CHECK (shipped IN (0, 1)),
  created_by     INTEGER REFERENCES users (id),
  created_at     TEXT NOT NULL,
  UNIQUE (key, version)
) STRICT;
)sql";

static_assert(kBeadApplicationId == 1113940324);

}  // namespace

const std::vector<Migration>& migrations() {
  static const std::vector<Migration> kMigrations = {
      {1, "patients, plans, sessions, trials, telemetry, events", kMigration1},
      {2, "trial kind, mode, outcome, selection and initiation", kMigration2},
      {3, "users, auth_tokens, audit_log; patients.owner_id", kMigration3},
      {4, "patients.disabled_at; plans.name; telemetry_by_time", kMigration4},
      {5, "sessions.duration_s", kMigration5},
      {6, "patient record, clinical_scores; sessions.created_by, active_s, notes", kMigration6},
      {7, "trials.assistance, assistance_change; events.by_user_id", kMigration7},
      {8, "reach_calibrations, exercise_presets", kMigration8},
  };
  return kMigrations;
}

int latest_schema_version() {
  return migrations().back().version;
}

Result<int> schema_version(Connection& connection) {
  auto version = connection.query_int64("PRAGMA user_version");
  if (!version) return version.error();
  return static_cast<int>(*version);
}

Error newer_version_error(const std::string& path, int file_version, int known_version) {
  return Error{engine::ErrorCode::db_newer_version,
               "database '" + path + "' has schema version " + std::to_string(file_version) +
                   ", but this build of bead knows schema versions up to " +
                   std::to_string(known_version) +
                   "; run a newer bead, or restore a backup made by this version. The file was "
                   "not changed.",
               ""};
}

Status apply_migrations(Connection& connection, const std::vector<Migration>& list) {
  for (std::size_t i = 0; i < list.size(); ++i) {
    if (list[i].version != static_cast<int>(i) + 1) {
      return Error{engine::ErrorCode::db_error,
                   "migration list is not numbered 1, 2, 3, ...: entry " + std::to_string(i) +
                       " has version " + std::to_string(list[i].version),
                   ""};
    }
  }
  const int known = list.empty() ? 0 : list.back().version;
  const char* db_path = sqlite3_db_filename(connection.handle(), "main");
  const std::string path = db_path != nullptr ? db_path : "";

  auto current = schema_version(connection);
  if (!current) return current.error();
  if (*current > known) return newer_version_error(path, *current, known);
  if (*current == known) return engine::Ok{};

  for (const Migration& migration : list) {
    if (migration.version <= *current) continue;
    auto tx = Transaction::begin(connection, Transaction::Mode::immediate);
    if (!tx) return tx.error();
    // Another connection may have migrated while we waited for the write lock.
    auto now = schema_version(connection);
    if (!now) return now.error();
    if (*now > known) return newer_version_error(path, *now, known);
    if (*now >= migration.version) continue;  // the transaction rolls back (nothing written)

    const std::string context = "applying migration " + std::to_string(migration.version) + " (" +
                                std::string(migration.description) + ")";
    auto applied = connection.exec(std::string(migration.sql), context);
    if (!applied) return applied.error();
    auto stamped =
        connection.exec("PRAGMA user_version = " + std::to_string(migration.version), context);
    if (!stamped) return stamped.error();
    auto committed = tx->commit();
    if (!committed) return committed.error();
  }
  return engine::Ok{};
}

}  // namespace bead::db
