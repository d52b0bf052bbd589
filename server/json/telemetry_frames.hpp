#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

#include "engine/therapy/sample.hpp"

namespace bead::server {

// JSON of the engine's records as the API shows them (docs/api.md).
nlohmann::json trial_to_json(const engine::TrialRecord& trial);
nlohmann::json event_to_json(const engine::SessionEvent& event);

struct TelemetryFrameConfig {
  double frame_interval_s = 0.02;  // 50 Hz frames
  int keep_every = 5;              // of 1 kHz samples: 200 Hz in the frames
};

// Builds the dashboard's telemetry frames from the full-rate samples of one session: keeps
// every n-th sample and closes a frame every frame_interval_s of session time.
class TelemetryFrameBuilder {
 public:
  explicit TelemetryFrameBuilder(TelemetryFrameConfig config = {});
  // Adds a sample; returns true when it began a new slot and so closed a frame (take() it).
  bool add(const engine::Sample& sample);
  bool empty() const { return count_ == 0 && ready_.empty(); }
  // The closed frame's JSON text; with none closed, the partial frame (e.g. before a state
  // change is sent, so that frames keep their order).
  std::string take();

 private:
  void reset();
  std::string close_frame();

  TelemetryFrameConfig config_;
  std::uint64_t seen_ = 0;
  std::size_t count_ = 0;
  std::int64_t slot_ = -1;
  std::int64_t input_seq_ = -1;  // the latest patient-screen input the frame's ticks applied
  std::string ready_;
  nlohmann::json t_, hand_, bead_, speed_, force_, trial_;
};

}  // namespace bead::server
