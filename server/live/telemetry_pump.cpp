#include "server/live/telemetry_pump.hpp"

#include <pthread.h>
#include <sched.h>

#include <span>

#include "engine/core/thread_name.hpp"
#include "server/http/http_types.hpp"
#include "server/json/analysis_json.hpp"

namespace bead::server {

TelemetryPump::TelemetryPump(db::RecordingWriter& writer, WsHub& hub, TelemetryPumpConfig config)
    : writer_(writer), hub_(hub), config_(config) {
  buffer_.resize(engine::SampleRing::capacity());
  thread_ = std::thread([this] {
    engine::name_this_thread("bead-pump");
    run();
  });
}

TelemetryPump::~TelemetryPump() {
  stopping_.store(true);
  thread_.join();
}

void TelemetryPump::add(std::int64_t session_id, std::shared_ptr<engine::Session> session) {
  live_count_.fetch_add(1);
  std::lock_guard lock(inbox_mutex_);
  auto analyzer = std::make_unique<engine::TrialAnalyzer>(session->schedule());
  inbox_.push_back(Live{session_id,
                        std::move(session),
                        TelemetryFrameBuilder(config_.frames),
                        std::move(analyzer),
                        {}});
}

bool TelemetryPump::wait_idle(std::chrono::milliseconds timeout) {
  std::unique_lock lock(inbox_mutex_);
  return idle_cv_.wait_for(lock, timeout, [this] { return live_count_.load() == 0; });
}

void TelemetryPump::publish_frame(Live& live) {
  if (live.frames.empty()) return;
  hub_.publish(live.id, std::make_shared<const std::string>(live.frames.take()), true);
}

bool TelemetryPump::drain(Live& live) {
  engine::Session& s = *live.session;
  // Read `finished` before draining: whatever the session produced before it finished is then
  // in the rings and is taken below.
  const bool finished = s.finished();
  const bool watched = hub_.subscriber_count(live.id) > 0;

  // Trial records first: a record is pushed after every sample of its trial, so once the samples
  // are drained below, each record taken here has all of its samples.
  engine::TrialRecord trial;
  while (s.trials().pop(trial)) live.pending_trials.push_back(trial);
  std::size_t n = 0;
  while (n < buffer_.size() && s.samples().pop(buffer_[n])) ++n;
  for (std::size_t i = 0; i < n; ++i) live.analyzer->add(buffer_[i]);
  if (n > 0) {
    writer_.submit_samples(live.id, std::span<const engine::Sample>(buffer_.data(), n));
    if (watched) {
      for (std::size_t i = 0; i < n; ++i)
        if (live.frames.add(buffer_[i])) publish_frame(live);
    }
  }
  const bool drained = n < buffer_.size();
  for (std::size_t i = 0; drained && i < live.pending_trials.size(); ++i) {
    const engine::TrialRecord& record = live.pending_trials[i];
    nlohmann::json metrics = trial_metrics_to_json(live.analyzer->analyze(record));
    writer_.submit_trial(live.id, record, dump_json(metrics), engine::kAnalysisVersion);
    if (watched) {
      publish_frame(live);
      nlohmann::json t = trial_to_json(record);
      t["metrics"] = std::move(metrics);
      hub_.publish(live.id,
                   std::make_shared<const std::string>(
                       dump_json({{"type", "trial"}, {"trial", std::move(t)}})),
                   false);
    }
  }
  if (drained) live.pending_trials.clear();
  engine::SessionEvent event;
  while (s.events().pop(event)) {
    writer_.submit_event(live.id, event);
    if (watched) {
      publish_frame(live);
      nlohmann::json frame =
          event.kind == engine::SessionEventKind::state_changed
              ? nlohmann::json{{"type", "state"},
                               {"state", std::string(to_string(event.state))},
                               {"t_s", event.t_s},
                               {"active_s", event.value}}
              : nlohmann::json{{"type", "event"}, {"event", event_to_json(event)}};
      hub_.publish(live.id, std::make_shared<const std::string>(dump_json(frame)), false);
    }
  }
  if (!finished || n == buffer_.size()) return false;
  if (watched) publish_frame(live);
  writer_.finish_session(live.id);
  s.release_rings();
  if (on_finished_) on_finished_(live.id, s);
  return true;
}

void TelemetryPump::run() {
  if (config_.realtime_priority > 0) {
    sched_param param{};
    param.sched_priority = config_.realtime_priority;
    (void)pthread_setschedparam(pthread_self(), SCHED_FIFO, &param);
  }
  std::chrono::steady_clock::time_point give_up{};
  while (true) {
    const bool stopping = stopping_.load();
    // At shutdown, sessions get a few seconds to reach their safe state and be drained.
    if (stopping && give_up == std::chrono::steady_clock::time_point{})
      give_up = std::chrono::steady_clock::now() + std::chrono::seconds(5);
    {
      std::lock_guard lock(inbox_mutex_);
      for (auto& l : inbox_) live_.push_back(std::move(l));
      inbox_.clear();
    }
    std::size_t done = 0;
    std::erase_if(live_, [&](Live& l) {
      const bool finished = drain(l);
      done += finished ? 1 : 0;
      return finished;
    });
    if (done > 0) {
      std::lock_guard lock(inbox_mutex_);
      live_count_.fetch_sub(done);
      idle_cv_.notify_all();
    }
    if (stopping && (live_.empty() || std::chrono::steady_clock::now() > give_up)) return;
    std::this_thread::sleep_for(config_.period);
  }
}

}  // namespace bead::server
