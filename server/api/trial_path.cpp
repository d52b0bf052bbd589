#include "server/api/trial_path.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <string>

#include "engine/trajectory/sample_times.hpp"
#include "server/api/plan_preview.hpp"
#include "server/json/json_reader.hpp"
#include "server/json/record_json.hpp"
#include "server/json/value_excerpt.hpp"

namespace bead::server {
namespace {

using engine::Result;
using nlohmann::json;

constexpr double kMaxTrialPathRateHz = 1000.0;

engine::SampleTimes times_for(double duration_s, double rate_hz) {
  auto times = engine::SampleTimes::make(std::max(0.0, duration_s), rate_hz, "rate_hz");
  return times ? *times : *engine::SampleTimes::make(0.0, 1.0, "rate_hz");
}

// The minimum-jerk model of the trial's first sub-movement, in session time; null when the trial
// did not move (or could not be analysed).
json fit_json(const engine::TrialMetrics& metrics, double rate_hz) {
  if (!metrics.movement) return nullptr;
  const engine::MovementMetrics& m = *metrics.movement;
  const engine::Quintic& model = m.min_jerk_fit.model;
  json t = json::array();
  json position = json::array();
  json speed = json::array();
  const engine::SampleTimes times = times_for(model.duration_s(), rate_hz);
  for (std::size_t i = 0; i < times.size(); ++i) {
    const engine::TrajectoryPoint p = model.at(times[i]);
    t.push_back(m.onset_s + times[i]);
    position.push_back(point_to_json(p.position));
    speed.push_back(p.velocity.norm());
  }
  return {{"t", std::move(t)},
          {"position", std::move(position)},
          {"speed", std::move(speed)},
          {"onset_s", m.onset_s},
          {"pmv_s", m.pmv.time_s},
          {"residual_area_m2", m.min_jerk_fit.residual_area_m2},
          {"adequate", m.min_jerk_fit.adequate}};
}

}  // namespace

Result<double> trial_path_rate_from_query(const RouteParams& params) {
  const auto text = params.query_param("rate_hz");
  if (!text) return kDefaultTrialPathRateHz;
  double rate = 0.0;
  const auto [end, ec] = std::from_chars(text->data(), text->data() + text->size(), rate);
  if (ec != std::errc() || end != text->data() + text->size() || !std::isfinite(rate) ||
      rate < 1.0 || rate > kMaxTrialPathRateHz) {
    return engine::invalid(
        "rate_hz", "rate_hz must be a number from 1 to 1000 (got '" + excerpt(*text) + "')");
  }
  return rate;
}

TrialPathBuilder::TrialPathBuilder(const engine::MovementSchedule& schedule,
                                   const engine::TrialRecord& trial, double rate_hz)
    : schedule_(schedule), trial_(trial), rate_hz_(rate_hz), analyzer_(schedule) {}

void TrialPathBuilder::keep(const engine::Sample& s) {
  t_.push_back(s.t_s);
  position_.push_back(point_to_json(s.hand_position));
  speed_.push_back(s.hand_velocity.norm());
  bead_.push_back(point_to_json(s.bead_position));
  force_.push_back(s.interaction_force.norm());
}

void TrialPathBuilder::add(const engine::Sample& s) {
  if (s.trial_index != trial_.index) return;
  analyzer_.add(s);
  const std::size_t k = seen_++;
  if (k == 0) {
    first_t_s_ = s.t_s;
    keep(s);
    return;
  }
  if (step_ == 0) {
    // The recording's rate from its first step: every k-th sample gives about rate_hz.
    const double dt = s.t_s - first_t_s_;
    const double per_sample = dt > 0.0 ? 1.0 / (dt * rate_hz_) : 1.0;
    step_ = static_cast<std::size_t>(std::max(1.0, std::round(per_sample)));
  }
  if (k % step_ == 0) {
    keep(s);
    last_.reset();
  } else {
    last_ = s;
  }
}

json TrialPathBuilder::finish(std::int64_t session_id, const std::vector<db::EventRow>& events) {
  if (last_) {
    keep(*last_);  // the trial's end is always drawn
    last_.reset();
  }
  json planned = nullptr;
  const auto index = static_cast<std::size_t>(trial_.index);
  if (index < schedule_.movements.size()) {
    const engine::Movement& m = schedule_.movements[index];
    const std::size_t option =
        trial_.selected_target >= 0
            ? std::min<std::size_t>(static_cast<std::size_t>(trial_.selected_target),
                                    m.option_count() - 1)
            : 0;
    const engine::Trajectory& path = m.option_path(option);
    planned = path_samples_json(path, times_for(path.duration_s(), rate_hz_), trial_.start_s);
  }
  json within = json::array();
  for (const db::EventRow& e : events) {
    if (e.t_s >= trial_.start_s && e.t_s <= trial_.end_s) within.push_back(event_row_json(e));
  }
  return {{"session_id", session_id},
          {"trial_index", trial_.index},
          {"start_s", trial_.start_s},
          {"end_s", trial_.end_s},
          {"t", std::move(t_)},
          {"position", std::move(position_)},
          {"speed", std::move(speed_)},
          {"bead", std::move(bead_)},
          {"force_n", std::move(force_)},
          {"planned", std::move(planned)},
          {"fit", fit_json(analyzer_.analyze(trial_), rate_hz_)},
          {"events", std::move(within)}};
}

}  // namespace bead::server
