// JSON of reach calibrations (docs/api.md "Reach calibration"): a patient's workspace, the
// record of a calibration, and the calibration exercise this robot offers.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>

#include "db/store.hpp"
#include "engine/analysis/reach_workspace.hpp"
#include "engine/device/robot_config.hpp"

namespace bead::server {

// The most points a calibration keeps for its views (those fitted may be more).
constexpr std::size_t kMaxKeptCalibrationPoints = 2000;

// {"centre": [x, y, z], "axes": [[...], [...], [...]] (the widest first), "semi_axes_m": [...],
//  "reach_m": {"forward", "back", "left", "right", "up", "down"}} (the patient's frame).
nlohmann::json workspace_to_json(const engine::ReachWorkspace& workspace);
std::optional<engine::ReachWorkspace> workspace_from_json(const nlohmann::json& j);

// {"id", "patient_id", "created_at", "recorded_by", "recorded_by_username", "session_id",
//  "source" ("session" | "points"), "notes", "point_count", "workspace", "points"}.
nlohmann::json reach_calibration_json(const db::ReachCalibrationRecord& record);

// The calibration exercise: active reaches with no assistance from the centre out to the edge of
// the robot's reach in eight directions around, and up and down; the patient goes as far as is
// comfortable (a movement that stops short times out and the hand returns).
nlohmann::json calibration_plan_json(const engine::RobotConfig& robot);

}  // namespace bead::server
