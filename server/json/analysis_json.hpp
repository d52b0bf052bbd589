#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "engine/analysis/movement_metrics.hpp"
#include "engine/analysis/trial_analysis.hpp"

namespace bead::server {

// The metrics as a JSON object with the names of docs/api.md ("onset_s", "pmv": {...},
// "min_jerk_fit": {...}); unknown optional metrics are null.
nlohmann::json metrics_to_json(const engine::MovementMetrics& metrics);
// A trial's: its movement's metrics (or {"error": "no movement found: ..."}) with the work
// done, the assistance ratio and, for forks, choice_correct and decision_time_s.
nlohmann::json trial_metrics_to_json(const engine::TrialMetrics& metrics);
// The same as one CSV header line and one row (nested names joined with '_': pmv_time_s).
std::string metrics_to_csv(const engine::MovementMetrics& metrics);

}  // namespace bead::server
