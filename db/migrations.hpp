#pragma once

// Numbered schema migrations. The schema version of a database file is its PRAGMA user_version:
// 0 for a new file, N after migration N. Each migration runs in its own transaction together
// with the user_version update, so a file is always at exactly one known version. Migrations
// are append-only: never edit a released one, add the next number.
//
// Version history:
//   1  patients, plans, sessions, trials, telemetry, events (+ application_id 'Bead').
//   2  trials: kind, mode, outcome, selected/intended target, robot_initiated, initiation_s,
//      stalls, assist_impulse_ns (defaults: a passive point-to-point reach).
//   3  users, auth_tokens (token hashes only), audit_log (append-only: triggers refuse UPDATE
//      and DELETE); patients.owner_id (NULL for patients created before accounts existed).
//   4  patients.disabled_at; plans.name (saved plans); telemetry_by_time.
//   5  sessions.duration_s: the plan's nominal duration (NULL for sessions from before, which
//      the server fills in when it opens the file).
//   6  patients: diagnosis, onset_date, dominant_hand; clinical_scores; sessions: created_by,
//      active_s, notes.
//   7  trials: assistance (NULL before), assistance_change (assist-as-needed); events.by_user_id.
//   8  reach_calibrations (a patient's workspaces, history kept); exercise_presets (versioned).

#include <cstdint>
#include <string_view>
#include <vector>

#include "db/connection.hpp"
#include "engine/core/result.hpp"

namespace bead::db {

struct Migration {
  int version = 0;  // 1, 2, 3, ... without gaps
  std::string_view description;
  std::string_view sql;  // one or more statements; no BEGIN/COMMIT
};

// PRAGMA application_id of a Bead database: the ASCII bytes "Bead" (0x42656164).
inline constexpr std::int32_t kBeadApplicationId = 0x42656164;

// The migrations of this build, in order.
const std::vector<Migration>& migrations();

// The schema version this build creates and understands (the last migration's version).
int latest_schema_version();

// PRAGMA user_version of `connection`'s main database.
engine::Result<int> schema_version(Connection& connection);

// Applies every migration in `list` whose version is above the file's user_version, each in its
// own BEGIN IMMEDIATE transaction (so two processes opening the same file at once do not apply
// a migration twice). Fails with "db_newer_version" when the file's version is above the last
// one in `list`, and with "db_error" when `list` is not numbered 1, 2, 3, ... . On failure the
// file stays at the last migration that committed.
engine::Status apply_migrations(Connection& connection, const std::vector<Migration>& list);
inline engine::Status apply_migrations(Connection& connection) {
  return apply_migrations(connection, migrations());
}

// The "db_newer_version" error for a file at `file_version` read by a build that knows up to
// `known_version`.
engine::Error newer_version_error(const std::string& path, int file_version, int known_version);

}  // namespace bead::db
