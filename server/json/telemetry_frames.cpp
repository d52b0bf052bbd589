#include "server/json/telemetry_frames.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include "server/http/http_types.hpp"
#include "server/json/json_reader.hpp"

namespace bead::server {

nlohmann::json trial_to_json(const engine::TrialRecord& t) {
  return {
      {"index", t.index},
      {"exercise", t.exercise_index},
      {"kind", std::string(to_string(t.kind))},
      {"mode", std::string(to_string(t.mode))},
      {"repetition", t.repetition},
      {"is_return", t.is_return},
      {"from", point_to_json(t.from)},
      {"target", point_to_json(t.target)},
      {"selected_target", t.selected_target},
      {"intended_target", t.intended_target},
      {"outcome", std::string(to_string(t.outcome))},
      {"robot_initiated", t.robot_initiated},
      {"initiation_s", t.initiation_s},
      {"stalls", t.stalls},
      {"assist_impulse_ns", t.assist_impulse_ns},
      {"assistance", std::isnan(t.assistance) ? nlohmann::json() : nlohmann::json(t.assistance)},
      {"assistance_change", std::string(engine::to_string(t.assistance_change))},
      {"start_s", t.start_s},
      {"end_s", t.end_s},
      {"planned_duration_s", t.planned_duration_s},
      {"movement_time_s", t.movement_time_s},
      {"tracking_rms_m", t.rms_hand_bead_m},
      {"tracking_max_m", t.max_hand_bead_m},
      {"endpoint_error_m", t.endpoint_error_m},
      {"peak_speed_m_per_s", t.peak_speed_m_per_s},
      {"completed", t.completed}};
}

nlohmann::json event_to_json(const engine::SessionEvent& e) {
  nlohmann::json j = {{"t_s", e.t_s}, {"kind", std::string(to_string(e.kind))}, {"value", e.value}};
  j["state"] = std::string(to_string(e.state));
  return j;
}

TelemetryFrameBuilder::TelemetryFrameBuilder(TelemetryFrameConfig config) : config_(config) {
  reset();
}

void TelemetryFrameBuilder::reset() {
  count_ = 0;
  input_seq_ = -1;
  t_ = nlohmann::json::array();
  hand_ = nlohmann::json::array();
  bead_ = nlohmann::json::array();
  speed_ = nlohmann::json::array();
  force_ = nlohmann::json::array();
  trial_ = nlohmann::json::array();
}

bool TelemetryFrameBuilder::add(const engine::Sample& s) {
  // A frame holds the samples of one frame_interval_s slot of session time.
  const auto slot = static_cast<std::int64_t>(s.t_s / config_.frame_interval_s + 1e-9);
  bool due = false;
  if (count_ > 0 && slot != slot_) {
    ready_ = close_frame();
    due = true;
  }
  slot_ = slot;
  input_seq_ = std::max(input_seq_, s.input_seq);
  if (seen_++ % static_cast<std::uint64_t>(config_.keep_every) == 0) {
    t_.push_back(s.t_s);
    hand_.push_back(point_to_json(s.hand_position));
    bead_.push_back(point_to_json(s.bead_position));
    speed_.push_back(s.hand_velocity.norm());
    force_.push_back(point_to_json(s.interaction_force));
    trial_.push_back(s.trial_index);
    ++count_;
  }
  return due;
}

std::string TelemetryFrameBuilder::close_frame() {
  nlohmann::json frame = {{"type", "telemetry"},
                          {"t_s", std::move(t_)},
                          {"hand", std::move(hand_)},
                          {"bead", std::move(bead_)},
                          {"speed_m_per_s", std::move(speed_)},
                          {"force_n", std::move(force_)},
                          {"trial_index", std::move(trial_)}};
  if (input_seq_ >= 0) frame["input_seq"] = input_seq_;
  reset();
  return dump_json(frame);
}

std::string TelemetryFrameBuilder::take() {
  if (ready_.empty() && count_ > 0) return close_frame();
  return std::exchange(ready_, std::string());
}

}  // namespace bead::server
