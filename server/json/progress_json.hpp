#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace bead::server {

// One session's analysed trials, for a patient's progress (GET /api/patients/{id}/progress).
struct SessionTrials {
  std::int64_t session_id = 0;
  std::string created_at;
  std::string state;
  std::vector<nlohmann::json> metrics;  // each analysed movement trial's "metrics"
};

// The metrics the progress charts show, by their names in a trial's metrics.
const std::vector<std::string>& progress_metric_names();

// Per session, in the order given (date order), the median of each metric over the trials that
// have it (nested ones as "min_jerk_fit.residual_area_m2"; choice_correct as the share of forks
// chosen right); metrics no trial has are left out.
nlohmann::json progress_json(std::int64_t patient_id, const std::vector<SessionTrials>& sessions);

}  // namespace bead::server
