#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

#include "engine/core/result.hpp"
#include "server/api/shared_store.hpp"
#include "server/http/router.hpp"
#include "server/json/plan_cache.hpp"

namespace bead::server {

// Reads of what a session recorded, as docs/api.md shows them. A session that ended in this
// process is settled first (SessionService::settle), so that these see all it recorded.

// GET /api/sessions/{id}/trials and /events.
engine::Result<nlohmann::json> stored_trials(SharedStore& store, std::int64_t session_id);
engine::Result<nlohmann::json> stored_events(SharedStore& store, std::int64_t session_id);

// One stored trial's recorded path, planned path and min-jerk model (server/api/trial_path.hpp);
// "not_found" (field index) for a trial that is not stored (yet). Reads through a connection of
// its own, so a long trial's samples hold up no other request.
engine::Result<nlohmann::json> stored_trial_path(const std::string& db_path, PlanCache& plans,
                                                 std::int64_t session_id, std::int64_t index,
                                                 const RouteParams& query);

// PATCH /api/sessions/{id}: {"notes"} (the therapist's, up to 2000 characters) replaced; the
// session's row (SessionService::session_list_entry shows it with its live figures).
engine::Result<db::SessionRecord> set_session_notes(SharedStore& store, std::int64_t session_id,
                                                    const nlohmann::json& body);

// Per session of the patient in date order, the median of each key metric over its analysed
// movements (returns to the start left out): the progress charts' data.
engine::Result<nlohmann::json> patient_progress(SharedStore& store, std::int64_t patient_id);

}  // namespace bead::server
