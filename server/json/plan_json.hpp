#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "engine/core/result.hpp"
#include "engine/device/robot_config.hpp"
#include "engine/therapy/loaded_plan.hpp"
#include "engine/therapy/movement_schedule.hpp"
#include "engine/therapy/plan.hpp"
#include "server/json/patient_model_json.hpp"

namespace bead::server {

// JSON mapping of session plans (docs/api.md "Plans") by the field tables of
// server/json/plan_schema.hpp: every exercise kind and therapy mode. Reading is strict: fields not
// of the exercise's kind and mode, wrong types and out-of-range values are Errors naming the field
// under `path`; then the plan is checked on the robot (engine/therapy/plan_check.hpp: points and
// planned paths inside the workspace, …). Writing gives the normal form, every field with its
// default, which reads back as the same plan.
engine::Result<engine::Plan> plan_from_json(const nlohmann::json& j, const std::string& path,
                                            const engine::RobotConfig& robot);
// The same, keeping the schedule the check expanded: the plan is expanded once.
engine::Result<engine::LoadedPlan> load_plan_json(const nlohmann::json& j, const std::string& path,
                                                  const engine::RobotConfig& robot);
nlohmann::json plan_to_json(const engine::Plan& plan);

// One movement of a plan's MovementSchedule as sessions list them (docs/api.md "Sessions":
// index, exercise, kind, mode, from, to, targets offered, nominal start_s and duration_s,
// is_return).
nlohmann::json movement_to_json(const engine::Movement& movement);

// The demo plan: a few passive point-to-point reaches, and a limp patient.
nlohmann::json demo_plan_json();
nlohmann::json demo_patient_model_json();

}  // namespace bead::server
