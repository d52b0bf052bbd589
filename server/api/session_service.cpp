#include "server/api/session_service.hpp"

#include <algorithm>
#include <charconv>
#include <chrono>
#include <optional>
#include <thread>

#include "db/clock.hpp"
#include "engine/core/thread_name.hpp"
#include "server/api/patient_access.hpp"
#include "server/api/reach_calibrations.hpp"
#include "server/api/stored_records.hpp"
#include "server/http/log.hpp"
#include "server/http/router.hpp"
#include "server/json/json_reader.hpp"
#include "server/json/plan_json.hpp"
#include "server/json/record_json.hpp"
#include "server/json/telemetry_frames.hpp"
#include "server/live/realtime_boost.hpp"

namespace bead::server {
namespace {

using engine::Error;
using engine::Result;
using nlohmann::json;

}  // namespace

Result<std::unique_ptr<SessionService>> SessionService::open(ServiceConfig config,
                                                             SharedStore& store, PlanCache& plans) {
  auto pump_store = db::Store::open(config.db_path);
  if (!pump_store) return pump_store.error();
  auto writer = db::RecordingWriter::open(config.db_path, config.recorder);
  if (!writer) return writer.error();
  std::unique_ptr<SessionService> service(new SessionService(std::move(config), store, plans));
  service->pump_store_ = std::make_unique<db::Store>(std::move(*pump_store));
  service->writer_ = std::move(*writer);
  service->runner_ = std::make_unique<engine::SessionRunner>(service->config_.runner);
  service->pump_ =
      std::make_unique<TelemetryPump>(*service->writer_, service->hub_, service->config_.pump);
  service->finisher_ = std::make_unique<WorkPool>(WorkPoolConfig{1, 100'000, "bead-finish"});
  service->pump_->on_finished([s = service.get()](std::int64_t id, const engine::Session& session) {
    // In memory first: the metric shows an e-stop at once, whatever the database does.
    if (const auto latency = session.estop_latency()) s->estop_latency_.record(latency->count());
    if (auto entry = s->live_entry(id)) s->finish(id, entry->session);
  });
  service->watchdog_ = std::thread([s = service.get()] {
    engine::name_this_thread("bead-watch");
    s->watch_storage();
  });
  return service;
}

SessionService::SessionService(ServiceConfig config, SharedStore& store, PlanCache& plans)
    : config_(std::move(config)), store_(store), plans_(plans) {
  config_.runner.rate_hz = config_.session.control_rate_hz;
}

SessionService::~SessionService() {
  shutdown();
}

void SessionService::finish(std::int64_t id, std::shared_ptr<engine::Session> session) {
  // The final state and time once more, through a connection of its own: they are right even
  // if the session's last state event did not reach the writer. Then everything it recorded is
  // committed before reads of it stop waiting; while that fails (the disk full) the session
  // stays unsettled, so that replies go on showing its live state, and it is tried again.
  const bool queued = finisher_->try_post([this, id, session] {
    {
      std::lock_guard lock(end_listener_mutex_);
      if (end_listener_) end_listener_(id);
    }
    db::SessionStateUpdate update;
    update.end_t_s = session->t_s();
    update.active_s = session->active_s();
    if (session->config().pacing == engine::Pacing::realtime)
      update.deadline_misses = static_cast<int>(session->deadline_misses());
    const bool stored =
        static_cast<bool>(pump_store_->set_session_state(id, session->state(), update));
    const bool flushed = stored && static_cast<bool>(writer_->flush());
    auto entry = live_entry(id);
    if (!entry) return;
    if (flushed) {
      std::lock_guard lock(entry->mutex);
      entry->settled.store(true);
      entry->settled_cv.notify_all();
      return;
    }
    std::unique_lock lock(watchdog_mutex_);
    if (!watchdog_wake_.wait_for(lock, std::chrono::milliseconds(500),
                                 [this] { return watchdog_stop_; }))
      finish(id, session);
  });
  if (!queued)
    log_error("the finisher's queue is full: session " + std::to_string(id) + " stays unsettled");
}

void SessionService::watch_storage() {
  std::unique_lock lock(watchdog_mutex_);
  while (!watchdog_wake_.wait_for(lock, std::chrono::milliseconds(100),
                                  [this] { return watchdog_stop_; })) {
    const auto waited = writer_ ? writer_->uncommitted_for() : std::nullopt;
    const bool fault = waited && *waited > config_.storage_fault_after;
    if (fault == storage_degraded_.load()) continue;
    storage_degraded_.store(fault);
    if (!fault) {
      log_event(LogLevel::info, "storage_recovered",
                {{"msg", "telemetry is being stored again; what was queued is being committed"}});
      continue;
    }
    storage_faults_.fetch_add(1);
    const double seconds = std::chrono::duration<double>(*waited).count();
    const auto error = writer_->last_error();
    int stopped = 0;
    std::vector<std::pair<std::int64_t, std::shared_ptr<engine::Session>>> sessions;
    {
      std::lock_guard live_lock(live_mutex_);
      for (const auto& [id, entry] : live_) sessions.emplace_back(id, entry->session);
    }
    for (const auto& [id, session] : sessions) {
      if (engine::is_terminal(session->state()) || !session->request(engine::SessionCommand::stop))
        continue;
      ++stopped;
      engine::SessionEvent event;
      event.t_s = session->t_s();
      event.kind = engine::SessionEventKind::storage_fault;
      event.state = engine::SessionState::stopped;
      event.value = seconds;
      writer_->submit_event(id, event);
    }
    log_event(LogLevel::error, "storage_fault",
              {{"uncommitted_s", std::to_string(seconds)},
               {"sessions_stopped", std::to_string(stopped)},
               {"error", error ? error->message : std::string()},
               {"msg", "telemetry could not be stored; running sessions were stopped safely"}});
  }
}

ServiceHealth SessionService::health() const {
  if (!storage_degraded_.load()) return {};
  return ServiceHealth{false,
                       "telemetry cannot be stored (the disk is full or the database is locked "
                       "by another program); running sessions were stopped safely and new ones "
                       "should not be started until it is fixed"};
}

int SessionService::shutdown() {
  {
    std::lock_guard lock(watchdog_mutex_);
    watchdog_stop_ = true;
  }
  watchdog_wake_.notify_all();
  if (watchdog_.joinable()) watchdog_.join();
  int stopped = 0;
  {
    std::lock_guard lock(live_mutex_);
    if (shutting_down_) return 0;
    shutting_down_ = true;  // from now on, start is refused
    for (auto& [id, entry] : live_)
      if (entry->session->request(engine::SessionCommand::stop)) ++stopped;
  }
  pump_->wait_idle(std::chrono::seconds(10));
  // Taken out under the lock, so that metrics() never sees one half destroyed. The pump goes
  // first: its last callbacks still use the writer.
  std::unique_ptr<TelemetryPump> pump;
  {
    std::lock_guard lock(live_mutex_);
    pump = std::move(pump_);
  }
  pump.reset();  // drains what is left, then joins
  // The sessions' final rows (a storage that is still failing does not hold the exit for long).
  finisher_->wait_idle(std::chrono::seconds(10));
  finisher_->shutdown();
  std::unique_ptr<engine::SessionRunner> runner;
  std::unique_ptr<db::RecordingWriter> writer;
  {
    std::lock_guard lock(live_mutex_);
    runner = std::move(runner_);
    writer = std::move(writer_);
  }
  runner.reset();  // joins the control workers
  if (writer) writer->flush();
  writer.reset();
  return stopped;
}

std::shared_ptr<SessionService::LiveSession> SessionService::live_entry(std::int64_t id) {
  std::lock_guard lock(live_mutex_);
  auto it = live_.find(id);
  return it == live_.end() ? nullptr : it->second;
}

std::shared_ptr<engine::Session> SessionService::live(std::int64_t id) {
  auto entry = live_entry(id);
  return entry ? entry->session : nullptr;
}

void SessionService::settle(std::int64_t id) {
  auto entry = live_entry(id);
  if (!entry || entry->settled.load() || !engine::is_terminal(entry->session->state())) return;
  // The pump settles an ended session within its run-out (0.2 s) and one writer batch.
  std::unique_lock lock(entry->mutex);
  entry->settled_cv.wait_for(lock, std::chrono::seconds(2), [&] { return entry->settled.load(); });
}

namespace {

Error foreign_session(std::int64_t session_id) {
  return Error{engine::ErrorCode::not_found,
               "session " + std::to_string(session_id) + " does not exist", "id"};
}

}  // namespace

std::optional<engine::Status> SessionService::check_live_session_access(std::int64_t session_id,
                                                                        const Principal& actor) {
  // A patient's owner never changes, so a live session is checked from memory: an e-stop's
  // request reads nothing from the database on its way to the robot.
  auto entry = live_entry(session_id);
  if (!entry) return std::nullopt;
  if (actor.role == "admin" || (entry->owner_id && *entry->owner_id == actor.user_id))
    return engine::Status{engine::Ok{}};
  return engine::Status{foreign_session(session_id)};
}

engine::Status SessionService::check_session_access(std::int64_t session_id,
                                                    const Principal& actor) {
  if (auto known = check_live_session_access(session_id, actor)) return *known;
  const auto foreign = [session_id] { return foreign_session(session_id); };
  return store_.with([&](db::Store& store) -> engine::Status {
    auto session = store.get_session(session_id);
    if (!session) return session.error();
    if (actor.role == "admin") return engine::Ok{};
    auto patient = store.get_patient(session->patient_id);
    if (!patient || !patient_visible(*patient, actor, "id")) return foreign();
    return engine::Ok{};
  });
}

Result<json> SessionService::list_patient_sessions(std::int64_t patient_id) {
  auto records =
      store_.with([&](db::Store& store) { return store.list_sessions_for_patient(patient_id); });
  if (!records) return records.error();
  json list = json::array();
  for (const auto& s : *records) list.push_back(session_list_entry(s));
  return json{{"sessions", list}};
}

json SessionService::session_json(const db::SessionRecord& s) {
  const auto entry = live_entry(s.id);
  json j = entry ? stored_session_json(s, &entry->plan->schedule)
                 : stored_session_json(s, schedule_of(plans_.get(s.plan_id, s.plan_json)));
  overlay_if_live(j, s);
  return j;
}

void SessionService::set_end_listener(std::function<void(std::int64_t)> listener) {
  std::lock_guard lock(end_listener_mutex_);
  end_listener_ = std::move(listener);
}

Result<json> SessionService::set_notes(std::int64_t id, const json& body) {
  auto record = set_session_notes(store_, id, body);
  if (!record) return record.error();
  return session_list_entry(*record);
}

Result<json> SessionService::set_live_assistance(std::int64_t id, const json& body,
                                                 const Principal& actor) {
  JsonReader r(body, "");
  r.only({"assistance", "stiffness_scale"});
  std::optional<double> assistance, stiffness_scale;
  if (r.has("assistance")) assistance = r.number("assistance", std::nullopt, 0.0, 1.0);
  if (r.has("stiffness_scale")) {
    stiffness_scale =
        r.number("stiffness_scale", std::nullopt, engine::TrialRunner::kMinStiffnessScale, 1.0);
  }
  if (!r.ok()) return *r.error();
  if (!assistance && !stiffness_scale) {
    return Error{engine::ErrorCode::missing_field,
                 "give the assistance (0 to 1) or the stiffness_scale (0.1 to 1, the share of "
                 "the exercise's planned guidance stiffness), or both",
                 "assistance"};
  }
  auto session = live(id);
  const engine::SessionState state =
      session ? session->target_state() : engine::SessionState::created;
  if (!session || (state != engine::SessionState::running && state != engine::SessionState::paused))
    return Error{engine::ErrorCode::invalid_transition,
                 std::string(session ? "the session is " + std::string(to_string(state))
                                     : "the session is not running") +
                     ": the assistance is changed while it runs or is paused (before it "
                     "starts, set the plan's assistance)",
                 ""};
  json answer = {{"session_id", id}};
  if (assistance) {
    session->live_assistance().request(*assistance, actor.user_id);
    answer["assistance"] = *assistance;
  }
  if (stiffness_scale) {
    session->live_stiffness().request(*stiffness_scale, actor.user_id);
    answer["stiffness_scale"] = *stiffness_scale;
  }
  return answer;
}

json SessionService::session_list_entry(const db::SessionRecord& s) {
  json j = session_summary_json(s);
  overlay_if_live(j, s);
  return j;
}

void SessionService::overlay_if_live(json& j, const db::SessionRecord& s) {
  if (auto entry = live_entry(s.id); entry && !entry->settled.load())
    overlay_live(j, *entry, s.pacing);
}

void SessionService::overlay_live(json& j, LiveSession& entry, const std::string& pacing) {
  const auto& session = entry.session;
  const engine::SessionState state = session->state();
  j["state"] = std::string(to_string(state));
  if (engine::is_terminal(state) && j["ended_at"].is_null()) {
    std::lock_guard lock(entry.mutex);
    if (entry.ended_at.empty()) entry.ended_at = db::utc_now_iso8601();
    j["ended_at"] = entry.ended_at;
  }
  j["t_s"] = session->t_s();
  j["active_s"] = session->active_s();
  j["trials_completed"] = session->trials_completed();
  if (pacing == "realtime") j["deadline_misses"] = session->deadline_misses();
}

Result<json> SessionService::create_session(const json& body, const Principal& actor) {
  JsonReader r(body, "");
  r.only({"patient_id", "plan", "plan_id", "patient_model", "pacing"});
  const auto patient_id = r.integer("patient_id", std::nullopt, 1, (1LL << 62));
  std::optional<std::int64_t> plan_id;
  if (r.has("plan_id")) plan_id = r.integer("plan_id", std::nullopt, 1, (1LL << 62));
  const std::string pacing = r.one_of("pacing", "realtime", {"realtime", "fast"});
  if (!r.ok()) return *r.error();
  if (r.has("plan") == plan_id.has_value()) {
    return Error{plan_id ? engine::ErrorCode::invalid_field : engine::ErrorCode::missing_field,
                 plan_id ? "give either plan or plan_id, not both"
                         : "plan is required (or the plan_id of a saved plan)",
                 "plan"};
  }
  // The patient may have a session (the store's lock held): it exists, actor may see it, and it
  // is not disabled.
  const auto patient_allows = [&](db::Store& store) -> engine::Status {
    auto patient = store.get_patient(patient_id);
    if (!patient) return Error{patient.error().code, patient.error().message, "patient_id"};
    if (auto ok = patient_visible(*patient, actor, "patient_id"); !ok) return ok.error();
    if (patient->disabled_at) {
      return Error{engine::ErrorCode::patient_disabled,
                   "patient " + std::to_string(patient_id) + " is disabled (since " +
                       *patient->disabled_at + "); enable them first (POST /api/patients/" +
                       std::to_string(patient_id) + "/enable) to start a session",
                   "patient_id"};
    }
    return engine::Ok{};
  };
  db::NewSession n;
  n.patient_id = patient_id;
  n.plan_id = plan_id;
  std::optional<engine::LoadedPlan> inline_plan;
  std::optional<FramedPlan> framed;
  if (!plan_id) {
    // Fitted to the patient (their arm, their reach) and stored as fitted; only for a patient
    // actor may see (what fitting says would tell of one they may not).
    if (auto ok = store_.with(patient_allows); !ok) return ok.error();
    auto fitted = frame_plan_for_patient(store_, patient_id, body.at("plan"), "plan");
    if (!fitted) return fitted.error();
    framed = std::move(*fitted);
    auto loaded = load_plan_json(framed->plan, "plan", config_.session.robot);
    if (!loaded) return loaded.error();
    n.plan_json = dump_json(plan_to_json(loaded->plan));
    n.trials_total = static_cast<int>(loaded->schedule.movements.size());
    n.duration_s = loaded->schedule.duration_s;
    inline_plan = std::move(*loaded);
  }
  auto model =
      patient_model_from_json(body.value("patient_model", json::object()), "patient_model");
  if (!model) return model.error();
  if (model->kind == engine::PatientKind::human && pacing != "realtime") {
    return Error{engine::ErrorCode::invalid_field,
                 "a person at a patient screen moves in real time: a session whose patient_model "
                 "has \"kind\": \"human\" needs \"pacing\": \"realtime\"",
                 "pacing"};
  }
  n.patient_model_json = dump_json(patient_model_to_json(*model));
  n.pacing = pacing;
  if (actor.user_id > 0) n.created_by = actor.user_id;
  if (plan_id) {
    // A saved plan of this patient, checked again for this server's robot. The check samples
    // every path, so it runs without the store lock (which commands, e-stop included, take).
    auto spec = store_.with([&](db::Store& store) -> Result<std::string> {
      if (auto ok = patient_allows(store); !ok) return ok.error();
      auto stored = store.get_plan(*plan_id);
      if (!stored && stored.error().code != engine::ErrorCode::not_found) return stored.error();
      if (!stored || stored->patient_id != patient_id) {
        return Error{engine::ErrorCode::not_found,
                     "plan " + std::to_string(*plan_id) + " does not exist for patient " +
                         std::to_string(patient_id),
                     "plan_id"};
      }
      return std::move(stored->spec_json);
    });
    if (!spec) return spec.error();
    auto loaded = plans_.get(*plan_id, *spec);
    if (!loaded) return loaded.error();
    n.trials_total = static_cast<int>((*loaded)->schedule.movements.size());
    n.duration_s = (*loaded)->schedule.duration_s;
  }
  auto record = store_.with([&](db::Store& store) -> Result<db::SessionRecord> {
    if (auto ok = patient_allows(store); !ok) return ok.error();
    return store.create_session(n);  // checks again that the plan is the patient's
  });
  if (!record) return record.error();
  if (inline_plan) plans_.put(record->plan_id, std::move(*inline_plan));
  json created = session_json(*record);
  if (framed) created["fitted"] = fitted_json(*framed);
  return created;
}

Result<json> SessionService::get_session(std::int64_t id) {
  settle(id);
  return read_session(id);
}

Result<json> SessionService::read_session(std::int64_t id) {
  auto record = store_.with([&](db::Store& store) { return store.get_session(id); });
  if (!record) return record.error();
  return session_json(*record);
}

Result<std::shared_ptr<engine::Session>> SessionService::build_session(
    const db::SessionRecord& record, const engine::LoadedPlan& plan) {
  auto model = patient_model_from_json(json::parse(record.patient_model_json, nullptr, false),
                                       "patient_model");
  if (!model) return model.error();
  engine::SessionConfig config = config_.session;
  config.pacing = record.pacing == "fast" ? engine::Pacing::fast : engine::Pacing::realtime;
  return std::make_shared<engine::Session>(config, plan.schedule, *model);
}

namespace {

// The command is honoured at the next tick; wait for it briefly so the reply shows it.
void wait_until_honoured(const engine::Session& session) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(200);
  while (session.state() != session.target_state() && !engine::is_terminal(session.state()) &&
         std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::microseconds(100));
}

}  // namespace

std::optional<Result<std::string>> SessionService::command_live(
    std::int64_t id, engine::SessionCommand command,
    std::chrono::steady_clock::time_point requested_at, Answer answer) {
  // Raised above the pump, so that an e-stop never waits for other work on this core: while it
  // reaches the session, and while this thread waits for the tick and makes the answer (each
  // wake-up from the wait would otherwise queue behind the machine's other work).
  std::optional<RealtimeBoost> boost;
  if (command == engine::SessionCommand::estop) boost.emplace(config_.estop_priority);
  auto entry = live_entry(id);
  if (!entry) return std::nullopt;
  auto requested = entry->session->request(command, requested_at);
  if (!requested) return Result<std::string>{requested.error()};
  wait_until_honoured(*entry->session);
  if (answer == Answer::none) return Result<std::string>{std::string()};
  return Result<std::string>{live_text(*entry)};
}

std::string SessionService::live_text(LiveSession& entry) {
  json live = {{"ended_at", nullptr}};
  overlay_live(live, entry, entry.pacing);
  std::string text = dump_json(live);  // {"ended_at":…,"state":…,…}
  text.pop_back();
  text += ',';
  text.append(entry.record_text, 1);  // without its '{'
  return text;
}

Result<json> SessionService::command(std::int64_t id, engine::SessionCommand command,
                                     std::chrono::steady_clock::time_point requested_at) {
  // A session on a control worker takes the command before anything is read from the database.
  if (auto answered = command_live(id, command, requested_at)) {
    if (!*answered) return answered->error();
    return json::parse(**answered, nullptr, false);
  }
  auto started = start_session(id, command, requested_at);
  if (!started) return started.error();
  wait_until_honoured(**started);
  return read_session(id);
}

Result<std::shared_ptr<engine::Session>> SessionService::start_session(
    std::int64_t id, engine::SessionCommand command,
    std::chrono::steady_clock::time_point requested_at) {
  db::SessionRecord record;
  std::optional<std::int64_t> owner_id;
  if (auto read = store_.with([&](db::Store& store) -> engine::Status {
        auto s = store.get_session(id);
        if (!s) return s.error();
        record = std::move(*s);
        if (auto patient = store.get_patient(record.patient_id)) owner_id = patient->owner_id;
        return engine::Ok{};
      });
      !read)
    return read.error();
  if (command != engine::SessionCommand::start || record.state != engine::SessionState::created) {
    return Error{engine::ErrorCode::invalid_transition,
                 "cannot " + std::string(to_string(command)) + " a session that is " +
                     std::string(to_string(record.state)),
                 ""};
  }
  // Built outside live_mutex_, which every command's lookup takes: an e-stop of another session
  // must not wait for this one's plan to be checked and its device to be made.
  auto plan = plans_.get(record.plan_id, record.plan_json);
  if (!plan) return plan.error();
  auto built = build_session(record, **plan);
  if (!built) return built.error();
  db::SessionStateUpdate update;
  update.started_at = db::utc_now_iso8601();
  record.state = engine::SessionState::running;
  record.started_at = update.started_at;
  json stored = stored_session_json(record, &(*plan)->schedule);
  for (const char* member :
       {"state", "ended_at", "t_s", "active_s", "trials_completed", "deadline_misses"})
    stored.erase(member);
  std::string stored_text = dump_json(stored);
  // Starts one at a time, and live_mutex_ (which every command's lookup takes) never across the
  // database: the store may wait for its lock for seconds, and an e-stop must not.
  std::lock_guard starting(start_mutex_);
  const auto already_live = [&]() -> std::optional<Result<std::shared_ptr<engine::Session>>> {
    std::lock_guard lock(live_mutex_);
    if (shutting_down_)
      return Error{engine::ErrorCode::shutting_down,
                   "the server is shutting down; start the session later", ""};
    if (auto it = live_.find(id); it != live_.end()) {
      // Started by another request meanwhile: this command goes to that one.
      auto requested = it->second->session->request(command, requested_at);
      if (!requested) return requested.error();
      return it->second->session;
    }
    return std::nullopt;
  };
  if (auto answer = already_live()) return *std::move(answer);
  auto requested = (*built)->request(engine::SessionCommand::start);
  if (!requested) return requested.error();
  {
    auto written = store_.with([&](db::Store& store) {
      return store.set_session_state(id, engine::SessionState::running, update);
    });
    if (!written) return written.error();
  }
  auto entry = std::make_shared<LiveSession>();
  entry->session = *built;
  entry->plan = *plan;
  entry->owner_id = owner_id;
  entry->record_text = std::move(stored_text);
  entry->pacing = record.pacing;
  {
    std::lock_guard lock(live_mutex_);
    if (!shutting_down_) {
      live_[id] = entry;
      pump_->add(id, *built);
      runner_->run(*built);
      return *built;
    }
  }
  (void)store_.with([&](db::Store& store) {
    return store.set_session_state(id, engine::SessionState::created, {});
  });
  return Error{engine::ErrorCode::shutting_down,
               "the server is shutting down; start the session later", ""};
}

}  // namespace bead::server
