#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "engine/core/result.hpp"
#include "engine/sim/robot_config.hpp"
#include "engine/therapy/plan.hpp"
#include "server/patient_model_json.hpp"

namespace bead::server {

// JSON mapping of session plans (docs/api.md "Plans").
// Reading is strict: unknown fields, wrong types, out-of-range values and points outside the
// robot's workspace are Errors naming the field under `path`.
engine::Result<engine::Plan> plan_from_json(const nlohmann::json& j, const std::string& path,
                                            const engine::RobotConfig& robot);
nlohmann::json plan_to_json(const engine::Plan& plan);

// The demo plan: a few passive point-to-point reaches, and a limp patient.
nlohmann::json demo_plan_json();
nlohmann::json demo_patient_model_json();

}  // namespace bead::server
