// A patient's reach calibrations (docs/api.md "Reach calibration") and the frame their plans are
// fitted to: the newest calibration and the affected side (server/json/plan_frame.hpp). Every
// function may wait for the database (the work pool calls them).
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

#include "engine/core/result.hpp"
#include "engine/device/robot_config.hpp"
#include "server/api/shared_store.hpp"
#include "server/http/authenticator.hpp"
#include "server/json/plan_frame.hpp"

namespace bead::server {

// POST /api/patients/{id}/calibrations: {"session_id"} (an ended session of the patient, its
// recorded hand positions) or {"points": [[x, y, z], ...]}, and "notes"; recorded by `actor`.
engine::Result<nlohmann::json> add_reach_calibration(SharedStore& store, std::int64_t patient_id,
                                                     const nlohmann::json& body,
                                                     const Principal& actor,
                                                     const engine::RobotConfig& robot);
// {"calibrations": [...], oldest first; "latest": the newest or null}.
engine::Result<nlohmann::json> list_reach_calibrations(SharedStore& store, std::int64_t patient_id);

// `plan` fitted to the patient: mirrored for their affected side, places relative to their
// newest calibration resolved; errors name fields under `path`.
engine::Result<FramedPlan> frame_plan_for_patient(SharedStore& store, std::int64_t patient_id,
                                                  const nlohmann::json& plan,
                                                  const std::string& path);

// What fitting did, for an answer: {"mirrored", "resolved_places", "calibrated", "reach"
// (server/json/reach_workspace_json.hpp, or null), "warnings": [{"field", "message"}]}.
nlohmann::json fitted_json(const FramedPlan& framed);

}  // namespace bead::server
