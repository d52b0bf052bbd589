// GET /api/sessions/{id}/trials/{index}/path (docs/api.md "Sessions"): one trial's recorded path
// for the session review, beside its planned path and the minimum-jerk model of its first
// sub-movement (engine/analysis/min_jerk_fit, the fit the trial's metrics were made with).
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <vector>

#include "db/store.hpp"
#include "engine/analysis/trial_analysis.hpp"
#include "engine/core/result.hpp"
#include "engine/therapy/movement_schedule.hpp"
#include "server/http/http_types.hpp"

namespace bead::server {

constexpr double kDefaultTrialPathRateHz = 100.0;

// ?rate_hz=1..1000 (default 100); an Error naming rate_hz otherwise.
engine::Result<double> trial_path_rate_from_query(const RouteParams& params);

// Takes a session's samples in time order (those of other trials are passed over) and keeps the
// trial's decimated to about rate_hz (every k-th sample from the first, and the last), while the
// analysis sees all of them.
class TrialPathBuilder {
 public:
  // `schedule` (the session's plan laid out) must outlive the builder.
  TrialPathBuilder(const engine::MovementSchedule& schedule, const engine::TrialRecord& trial,
                   double rate_hz);

  void add(const engine::Sample& sample);

  // {"session_id", "trial_index", "start_s", "end_s", "t", "position", "speed", "bead",
  //  "force_n", "planned", "fit", "events"}; `events` are the session's (those within the trial
  //  are kept).
  nlohmann::json finish(std::int64_t session_id, const std::vector<db::EventRow>& events);

 private:
  void keep(const engine::Sample& sample);

  const engine::MovementSchedule& schedule_;
  engine::TrialRecord trial_;
  double rate_hz_;
  engine::TrialAnalyzer analyzer_;
  std::size_t seen_ = 0;  // samples of the trial so far
  std::size_t step_ = 0;  // k, known from the second sample's time step
  double first_t_s_ = 0.0;
  std::optional<engine::Sample> last_;  // the last sample seen, when it was not kept
  nlohmann::json t_ = nlohmann::json::array();
  nlohmann::json position_ = nlohmann::json::array();
  nlohmann::json speed_ = nlohmann::json::array();
  nlohmann::json bead_ = nlohmann::json::array();
  nlohmann::json force_ = nlohmann::json::array();
};

}  // namespace bead::server
