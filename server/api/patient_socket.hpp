// /ws/sessions/{id}/patient: the patient screen's WebSocket (docs/api.md "Patient screens"). It
// sends what the therapist's socket sends of the session (telemetry, state, trial and event
// frames) after a hello with only what the screen shows, and takes the person's input frames,
// which go from the io thread to the session's tick without a lock or the database.
#pragma once

#include "server/api/api_routes.hpp"
#include "server/api/session_service.hpp"
#include "server/http/router.hpp"

namespace bead::server {

void add_patient_websocket(Router& router, SessionService& service, const ApiRoutesConfig& config);

}  // namespace bead::server
