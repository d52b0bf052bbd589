// What the patient routes take (docs/api.md "Patients"): the body of POST /api/patients, the
// body of PATCH /api/patients/{id} (any non-empty subset of the same fields, checked the same
// way) and the query of GET /api/patients. Errors name the field (or the query parameter).
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "db/store.hpp"
#include "engine/core/result.hpp"
#include "server/http/http_types.hpp"

namespace bead::server {

// display_name (required, 1..100 characters after trimming), birth_year (1900..this year),
// affected_side (left | right | both | unknown, default unknown), notes (up to 2000 characters),
// diagnosis (up to 200 characters), onset_date (YYYY-MM-DD, not after today), dominant_hand
// (left | right | ambidextrous | unknown, default unknown).
engine::Result<db::NewPatient> new_patient_from_json(const nlohmann::json& body);

// The fields given, with the checks of new_patient_from_json; birth_year and onset_date null
// clear them (no other field may be null). An empty body is refused: there is nothing to change.
engine::Result<db::PatientUpdate> patient_update_from_json(const nlohmann::json& body);

// ?q=TEXT (up to 100 characters; a substring of display_name or notes, case-insensitive) and
// ?include_disabled=true|false (default false). owner_id is left to the caller.
engine::Result<db::PatientFilter> patient_filter_from_query(const RouteParams& params);

}  // namespace bead::server
