#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "db/recording_writer.hpp"
#include "engine/analysis/trial_analysis.hpp"
#include "engine/therapy/session.hpp"
#include "server/json/telemetry_frames.hpp"
#include "server/live/ws_hub.hpp"

namespace bead::server {

struct TelemetryPumpConfig {
  std::chrono::milliseconds period{5};
  // SCHED_FIFO priority for the pump thread (0: normal scheduling), below the control workers'
  // 50 so it never delays a tick, above everything else on the machine so the dashboard's
  // frames and the writer's samples do not wait for other work. Taken only where permitted.
  int realtime_priority = 0;
  TelemetryFrameConfig frames;
};

// Drains every live session's rings (docs/architecture.md "Threads and data flow"): full-rate
// samples, trials and events to the database writer; decimated telemetry frames, trials and
// state/safety events to the session's WebSocket subscribers. Runs on its own thread; never touches
// a control tick.
class TelemetryPump {
 public:
  // Called on the pump thread once a session is finished and everything it produced has been
  // handed to the writer.
  using FinishedCallback = std::function<void(std::int64_t session_id, const engine::Session&)>;

  TelemetryPump(db::RecordingWriter& writer, WsHub& hub, TelemetryPumpConfig config = {});
  ~TelemetryPump();
  TelemetryPump(const TelemetryPump&) = delete;
  TelemetryPump& operator=(const TelemetryPump&) = delete;

  void on_finished(FinishedCallback callback) { on_finished_ = std::move(callback); }
  void add(std::int64_t session_id, std::shared_ptr<engine::Session> session);
  std::size_t live_count() const { return live_count_.load(); }
  // Blocks until every session added so far has finished and been drained (bounded by timeout).
  bool wait_idle(std::chrono::milliseconds timeout);

 private:
  struct Live {
    std::int64_t id = 0;
    std::shared_ptr<engine::Session> session;
    TelemetryFrameBuilder frames;
    // Every trial is analysed here as its record arrives (never on the control tick).
    std::unique_ptr<engine::TrialAnalyzer> analyzer;
    // Records taken before the samples drained after them: all their samples were pushed first.
    std::vector<engine::TrialRecord> pending_trials;
  };
  void run();
  bool drain(Live& live);  // true when the session is finished and fully drained
  void publish_frame(Live& live);

  db::RecordingWriter& writer_;
  WsHub& hub_;
  TelemetryPumpConfig config_;
  FinishedCallback on_finished_;
  std::vector<engine::Sample> buffer_;
  std::vector<Live> live_;  // pump thread only
  std::mutex inbox_mutex_;
  std::condition_variable idle_cv_;
  std::vector<Live> inbox_;
  std::atomic<std::size_t> live_count_{0};
  std::atomic<bool> stopping_{false};
  std::thread thread_;
};

}  // namespace bead::server
