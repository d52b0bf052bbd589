#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "db/store.hpp"

namespace bead::server {

// An analysed movement trial: its therapy mode ("passive", "active_assisted", "active") and its
// "metrics".
struct AnalysedTrial {
  std::string mode;
  nlohmann::json metrics;
};

// One session's analysed trials, for a patient's progress (GET /api/patients/{id}/progress).
struct SessionTrials {
  std::int64_t session_id = 0;
  std::string created_at;
  std::string state;
  std::vector<AnalysedTrial> trials;
  std::optional<std::string> started_at;
};

// A stored session's analysed movement trials (returns, trials not analysed yet and trials whose
// analysis failed left out).
SessionTrials analysed_session(const db::SessionRecord& session,
                               const std::vector<db::TrialRow>& trials);

// The metrics the progress charts show, by their names in a trial's metrics.
const std::vector<std::string>& progress_metric_names();

// Per session, in the order given (date order), the median of each metric over the trials that
// have it (nested ones as "min_jerk_fit.residual_area_m2"; choice_correct as the share of forks
// chosen right), over all its trials ("medians") and over those of each mode apart ("modes":
// {"active": {"trials", "medians"}, ...}, the modes it has); metrics no trial has are left out.
// "date" is when it started (when it was made, if it never started); "ended_early" says it was
// aborted or interrupted.
nlohmann::json progress_json(std::int64_t patient_id, const std::vector<SessionTrials>& sessions);

// Per progress metric, {"low", "high"}: the `low_quantile` and `high_quantile` (0..1, linear
// between ranks) of its values over `trials` (each a trial's "metrics"); metrics none has are
// left out.
nlohmann::json metric_bands(const std::vector<nlohmann::json>& trials, double low_quantile,
                            double high_quantile);

}  // namespace bead::server
