// JSON of stored records (patients, sessions, trials, events) as the API returns them. Shared by
// the live API (server/api/session_service) and the exports, which read a database of their own.
#pragma once

#include <nlohmann/json.hpp>

#include "db/accounts.hpp"
#include "db/store.hpp"
#include "engine/therapy/movement_schedule.hpp"

namespace bead::server {

nlohmann::json patient_json(const db::PatientRecord& patient);
// Users without their password hash; audit entries as GET /api/audit lists them.
nlohmann::json user_json(const db::UserRecord& user);
nlohmann::json audit_entry_json(const db::AuditEntry& entry);

// A session as a list shows it: what its row keeps (plan, patient model, state, times, trial
// counts, the plan's nominal duration), without the plan's movements, so that listing sessions
// expands no plan. "duration_s" is null for a session from before schema version 5 whose plan
// this build refuses (server/api/session_durations.hpp fills in the others).
nlohmann::json session_summary_json(const db::SessionRecord& session);

// A session as stored: the summary with the plan's nominal duration and its movement list from
// `schedule`, the plan laid out for the server's robot (null for a plan this build refuses:
// no movements, the duration the row keeps, else 0). The live overlay of a session still
// running is SessionService's.
nlohmann::json stored_session_json(const db::SessionRecord& session,
                                   const engine::MovementSchedule* schedule);

// A saved plan: {"id", "patient_id", "name", "plan", "created_at", "trials_total",
// "duration_s"} (from `schedule`, the plan laid out for the robot: its number of movements and
// nominal duration; null: 0).
nlohmann::json saved_plan_json(const db::PlanRecord& plan,
                               const engine::MovementSchedule* schedule);

// A trial with its stored "metrics" object and "analysis_version".
nlohmann::json trial_row_json(const db::TrialRow& row);

// An event with "state" (null unless a state change) and "created_at".
nlohmann::json event_row_json(const db::EventRow& row);

}  // namespace bead::server
