#pragma once

#include "server/api/services.hpp"
#include "server/http/router.hpp"

namespace bead::server {

// Fitting therapy to the patient (docs/api.md "Reach calibration", "Exercise library"):
// GET /api/calibration/plan; POST and GET /api/patients/{id}/calibrations; GET and POST
// /api/presets, GET /api/presets/{id} and /api/presets/{id}/picture.svg (?patient_id).
void add_fit_routes(Router& router, Services& services);

}  // namespace bead::server
