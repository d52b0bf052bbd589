#pragma once

#include <nlohmann/json.hpp>

#include "engine/device/robot_config.hpp"

namespace bead::server {

// What the progress charts draw as "healthy": the middle 80 % (10th to 90th percentile) of each
// metric over the reaches of a few simulated healthy patients, in active mode (their own
// control, as a patient's active trials), on this server's robot. Simulated, not measured
// people, and said so in its label. Deterministic (fixed plan, models and seeds: `bead
// simulate` with the plan and each model in the answer gives the same trials); computed at the
// first call, a second or two, then kept. {"label", "mode", "patients", "plan",
// "patient_models", "metrics": {name: {"low", "high"}}}.
const nlohmann::json& healthy_reference(const engine::RobotConfig& robot);

}  // namespace bead::server
