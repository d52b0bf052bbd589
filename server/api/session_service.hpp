#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <thread>

#include "db/recording_writer.hpp"
#include "db/store.hpp"
#include "engine/core/result.hpp"
#include "engine/therapy/session.hpp"
#include "engine/therapy/session_runner.hpp"
#include "server/api/service_metrics.hpp"
#include "server/api/shared_store.hpp"
#include "server/http/authenticator.hpp"
#include "server/http/http_types.hpp"
#include "server/http/work_pool.hpp"
#include "server/json/plan_cache.hpp"
#include "server/live/telemetry_pump.hpp"
#include "server/live/ws_hub.hpp"

namespace bead::server {

struct ServiceConfig {
  std::string db_path = "data/bead.db";
  engine::SessionConfig session;  // control rate, robot, arm and safety defaults
  engine::SessionRunnerConfig runner;
  db::RecorderConfig recorder;
  TelemetryPumpConfig pump;
  // SCHED_FIFO priority of an io thread while it hands an e-stop to its session: above the
  // pump's (20 by default), below the control workers' (50). 0: never raised.
  int estop_priority = 30;
  // Telemetry that cannot be committed for longer than this (disk full, the database locked by
  // another process) stops every running session safely, and /healthz says degraded.
  std::chrono::milliseconds storage_fault_after{2000};
};

// What GET /healthz says: ok, or degraded with a sentence for the operator.
struct ServiceHealth {
  bool ok = true;
  std::string reason;
};

// Sessions: created in the store, run on the control workers, their telemetry through the pump,
// and what a session on a worker shows until the database has everything it recorded. Patients
// and plans are PatientService's; reads of what a session recorded are free functions
// (server/api/stored_records.hpp). Every method is safe to call from any thread and returns
// JSON as docs/api.md shows it, or an Error whose code the routes map to a status.
class SessionService {
 public:
  // `store` and `plans` are shared with the rest of the application and outlive the service.
  static engine::Result<std::unique_ptr<SessionService>> open(ServiceConfig config,
                                                              SharedStore& store, PlanCache& plans);
  ~SessionService();

  // Who may see a session: that of its patient (PatientService::check_patient_access).
  engine::Status check_session_access(std::int64_t session_id, const Principal& actor);
  // The same for a session on a control worker, from memory; nullopt for any other session
  // (only the database can tell). Never waits.
  std::optional<engine::Status> check_live_session_access(std::int64_t session_id,
                                                          const Principal& actor);

  // Newest first, each as get_session shows it without the plan's movements (a list lays out
  // no plan), with the live figures of a live one.
  engine::Result<nlohmann::json> list_patient_sessions(std::int64_t patient_id);

  // "not_found" (field patient_id) when the patient does not exist or actor may not see it;
  // "patient_disabled" (field patient_id) for a disabled patient. The body has either a "plan"
  // or the "plan_id" of one of the patient's stored plans ("not_found", field plan_id).
  engine::Result<nlohmann::json> create_session(const nlohmann::json& body, const Principal& actor);
  engine::Result<nlohmann::json> get_session(std::int64_t id);
  // `requested_at`: when the request arrived (for the e-stop latency); default now.
  engine::Result<nlohmann::json> command(std::int64_t id, engine::SessionCommand command,
                                         std::chrono::steady_clock::time_point requested_at = {});
  // The command for a session on a control worker, answered from memory once the tick has
  // honoured it (within 200 ms): never reads the database, so an io thread may call it (the
  // E-STOP's way). The answer is the session's JSON text, as get_session shows it, or "" when
  // `answer` is Answer::none (a WebSocket's command result does not carry it). nullopt when the
  // session is not on a worker (then command() does it).
  enum class Answer { session, none };
  std::optional<engine::Result<std::string>> command_live(
      std::int64_t id, engine::SessionCommand command,
      std::chrono::steady_clock::time_point requested_at = {}, Answer answer = Answer::session);
  // For a session that has ended in this process, waits until all it recorded is committed,
  // so that a read after "completed" or "aborted" sees every trial, event and sample.
  void settle(std::int64_t id);

  WsHub& hub() { return hub_; }
  // PATCH /api/sessions/{id}: the therapist's notes replaced (set_session_notes); the session as
  // a list shows it, with the live figures of a live one.
  engine::Result<nlohmann::json> set_notes(std::int64_t id, const nlohmann::json& body);
  // POST /api/sessions/{id}/assistance {"assistance": 0..1, "stiffness_scale": 0.1..1, one or
  // both}: the running session's current exercise runs with them from the next tick on (ramped
  // in; the assistance within its rule's bounds; the stiffness a share of the planned), an
  // `assistance_changed` / `stiffness_changed` event by `actor`. "invalid_transition" unless
  // the session runs or is paused. Never reads the database.
  engine::Result<nlohmann::json> set_live_assistance(std::int64_t id, const nlohmann::json& body,
                                                     const Principal& actor);

  // Told (on the finisher thread) when a session has ended, its final row being written: the
  // patient screens of the session end (server/api/patient_socket). Replaces the one before.
  void set_end_listener(std::function<void(std::int64_t session_id)> listener);

  // The session on a control worker (started, not yet gone), or null. Takes the live map's
  // lock briefly, never the database's.
  std::shared_ptr<engine::Session> live_session(std::int64_t id) { return live(id); }

  // From memory, never waits (an io thread answers /healthz).
  ServiceHealth health() const;
  // For GET /metrics (server/api/service_metrics.cpp). Any thread.
  ServiceMetrics metrics();
  // Stops every running session safely (the robot braked, disabled) and waits until its
  // telemetry is committed; afterwards starts are refused. Returns how many sessions it stopped.
  int shutdown();
  std::size_t realtime_workers() const;  // 0 after shutdown()

 private:
  SessionService(ServiceConfig config, SharedStore& store, PlanCache& plans);
  std::shared_ptr<engine::Session> live(std::int64_t id);
  // A session as GET /api/sessions/{id} shows it (with its plan's movements), and as a list
  // does (without them: a list expands no plan); both with the live figures of a live one.
  nlohmann::json session_json(const db::SessionRecord& record);
  nlohmann::json session_list_entry(const db::SessionRecord& record);
  engine::Result<std::shared_ptr<engine::Session>> build_session(const db::SessionRecord& record,
                                                                 const engine::LoadedPlan& plan);

  ServiceConfig config_;
  SharedStore& store_;
  PlanCache& plans_;  // the stored plans, loaded for this server's robot
  WsHub hub_;
  std::unique_ptr<db::RecordingWriter> writer_;
  std::unique_ptr<engine::SessionRunner> runner_;
  std::unique_ptr<TelemetryPump> pump_;
  // A session started in this process. Kept after it ends (without its rings' contents) so
  // that replies can show its live figures until the database has everything.
  struct LiveSession {
    std::shared_ptr<engine::Session> session;
    PlanCache::Loaded plan;                // the plan it runs
    std::optional<std::int64_t> owner_id;  // the patient's therapist (fixed once created)
    std::atomic<bool> settled{false};      // ended, and the writer has committed all it recorded
    std::mutex mutex;
    std::condition_variable settled_cv;
    std::string ended_at;  // when this process first saw it terminal, until the record has it
    // The session as stored when it started, without the live members (fixed), as JSON text:
    // a command's answer splices the live members in front (a long plan's movements make this
    // some hundred kB, too much to copy and serialise again on the E-STOP's way).
    std::string record_text;
    std::string pacing;
  };
  // The session's JSON text: its live members, then record_text's.
  std::string live_text(LiveSession& entry);
  // The live figures (state, times, trials) over the stored ones of `j`.
  void overlay_live(nlohmann::json& j, LiveSession& entry, const std::string& pacing);
  void overlay_if_live(nlohmann::json& j, const db::SessionRecord& record);
  std::shared_ptr<LiveSession> live_entry(std::int64_t id);
  // The session as stored (with its live state), without waiting for it to settle.
  engine::Result<nlohmann::json> read_session(std::int64_t id);
  // Builds a session that is not on a worker yet and hands it to one; only `start` of a created
  // session may (else invalid_transition).
  engine::Result<std::shared_ptr<engine::Session>> start_session(
      std::int64_t id, engine::SessionCommand command,
      std::chrono::steady_clock::time_point requested_at);
  std::mutex start_mutex_;      // one start at a time (it writes the store)
  std::mutex live_mutex_;       // never held across the store: commands take it
  bool shutting_down_ = false;  // guarded by live_mutex_
  std::map<std::int64_t, std::shared_ptr<LiveSession>> live_;
  std::unique_ptr<db::Store> pump_store_;   // finisher thread only: a session's final row
  engine::LatencyHistogram estop_latency_;  // written by the pump thread only

  // An ended session's final row and its settling, off the pump (the store may wait for its
  // lock for seconds; the pump must go on draining the other sessions).
  void finish(std::int64_t id, std::shared_ptr<engine::Session> session);
  std::mutex end_listener_mutex_;
  std::function<void(std::int64_t)> end_listener_;
  std::unique_ptr<WorkPool> finisher_;

  // The storage watchdog: every 100 ms, telemetry uncommitted for longer than
  // storage_fault_after stops every running session (with a storage_fault event).
  void watch_storage();
  std::thread watchdog_;
  std::mutex watchdog_mutex_;
  std::condition_variable watchdog_wake_;
  bool watchdog_stop_ = false;  // guarded by watchdog_mutex_
  std::atomic<bool> storage_degraded_{false};
  std::atomic<std::uint64_t> storage_faults_{0};
};

}  // namespace bead::server
