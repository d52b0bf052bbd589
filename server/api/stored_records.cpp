#include "server/api/stored_records.hpp"

#include <algorithm>

#include "server/api/trial_path.hpp"
#include "server/json/json_reader.hpp"
#include "server/json/progress_json.hpp"
#include "server/json/record_json.hpp"

namespace bead::server {
namespace {

using engine::Error;
using engine::Result;
using nlohmann::json;

constexpr std::size_t kMaxSessionNotesCharacters = 2000;

}  // namespace

Result<json> stored_trials(SharedStore& store, std::int64_t session_id) {
  auto rows = store.with([&](db::Store& s) { return s.list_trials(session_id); });
  if (!rows) return rows.error();
  json list = json::array();
  for (const auto& row : *rows) list.push_back(trial_row_json(row));
  return json{{"trials", list}};
}

Result<json> stored_events(SharedStore& store, std::int64_t session_id) {
  auto rows = store.with([&](db::Store& s) { return s.list_events(session_id); });
  if (!rows) return rows.error();
  json list = json::array();
  for (const auto& row : *rows) list.push_back(event_row_json(row));
  return json{{"events", list}};
}

Result<json> stored_trial_path(const std::string& db_path, PlanCache& plans,
                               std::int64_t session_id, std::int64_t index,
                               const RouteParams& query) {
  auto rate_hz = trial_path_rate_from_query(query);
  if (!rate_hz) return rate_hz.error();
  auto store = db::Store::open(db_path);
  if (!store) return store.error();
  auto session = store->get_session(session_id);
  if (!session) return session.error();
  auto trials = store->list_trials(session_id);
  if (!trials) return trials.error();
  const auto row = std::find_if(trials->begin(), trials->end(),
                                [&](const db::TrialRow& t) { return t.trial.index == index; });
  if (row == trials->end()) {
    return Error{engine::ErrorCode::not_found,
                 "session " + std::to_string(session_id) + " has no stored trial " +
                     std::to_string(index) + " (" + std::to_string(trials->size()) +
                     " stored so far)",
                 "index"};
  }
  auto events = store->list_events(session_id);
  if (!events) return events.error();
  const auto plan = plans.get(session->plan_id, session->plan_json);
  const engine::MovementSchedule none;
  TrialPathBuilder builder(plan ? (*plan)->schedule : none, row->trial, *rate_hz);
  auto read = store->for_each_sample_between(session_id, row->trial.start_s, row->trial.end_s,
                                             [&](const engine::Sample& s) { builder.add(s); });
  if (!read) return read.error();
  return builder.finish(session_id, *events);
}

Result<db::SessionRecord> set_session_notes(SharedStore& store, std::int64_t session_id,
                                            const json& body) {
  JsonReader r(body, "");
  r.only({"notes"});
  const std::string notes = r.string("notes", std::nullopt, kMaxSessionNotesCharacters);
  if (!r.ok()) return *r.error();
  return store.with([&](db::Store& s) { return s.set_session_notes(session_id, notes); });
}

Result<json> patient_progress(SharedStore& store, std::int64_t patient_id) {
  auto sessions = store.with([&](db::Store& s) -> Result<std::vector<SessionTrials>> {
    if (auto p = s.get_patient(patient_id); !p) return p.error();
    auto records = s.list_sessions_for_patient(patient_id);
    if (!records) return records.error();
    std::vector<SessionTrials> out;
    for (auto it = records->rbegin(); it != records->rend(); ++it) {  // oldest first
      auto trials = s.list_trials(it->id);
      if (!trials) return trials.error();
      out.push_back(analysed_session(*it, *trials));
    }
    return out;
  });
  if (!sessions) return sessions.error();
  return progress_json(patient_id, *sessions);
}

}  // namespace bead::server
