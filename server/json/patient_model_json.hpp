#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "engine/core/result.hpp"
#include "engine/sim/patient_model.hpp"

namespace bead::server {

// JSON mapping of the simulated patient (docs/api.md "Patient model"). Strict: unknown fields,
// wrong types and out-of-range values are Errors naming the field under `path`.
engine::Result<engine::PatientModel> patient_model_from_json(const nlohmann::json& j,
                                                             const std::string& path);
nlohmann::json patient_model_to_json(const engine::PatientModel& model);

}  // namespace bead::server
