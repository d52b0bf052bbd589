#include "server/api/session_continuation.hpp"

#include <cmath>
#include <string>

namespace bead::server {

using engine::Error;
using nlohmann::json;

engine::Result<json> continue_session(Services& services, std::int64_t id, const Principal& actor) {
  services.sessions->settle(id);
  auto record = services.store.with([&](db::Store& store) { return store.get_session(id); });
  if (!record) return record.error();
  const std::string name = "session " + std::to_string(id);
  if (!engine::is_terminal(record->state)) {
    return Error{engine::ErrorCode::invalid_transition,
                 name + " is " + std::string(to_string(record->state)) +
                     ": stop it before continuing its plan in a new session",
                 ""};
  }
  if (record->state == engine::SessionState::completed ||
      record->trials_completed >= record->trials_total) {
    return Error{engine::ErrorCode::invalid_transition,
                 name + " ran all its " + std::to_string(record->trials_total) +
                     " trials: there is nothing left of its plan to continue",
                 ""};
  }
  // The trials are done in order: the first one not completed is where the session ended.
  json plan = json::parse(record->plan_json);
  plan["start_at_trial"] = plan.value("start_at_trial", 0) + record->trials_completed;
  // Each exercise goes on with the assistance its last trial ran with (its rule's, or the
  // therapist's), not the plan's first value.
  auto trials = services.store.with([&](db::Store& store) { return store.list_trials(id); });
  if (!trials) return trials.error();
  for (const db::TrialRow& row : *trials) {
    const auto e = static_cast<std::size_t>(row.trial.exercise_index);
    if (row.trial.is_return || std::isnan(row.trial.assistance) || e >= plan["exercises"].size())
      continue;
    plan["exercises"][e]["assistance"] = row.trial.assistance;
  }
  const json body = {{"patient_id", record->patient_id},
                     {"plan", std::move(plan)},
                     {"patient_model", json::parse(record->patient_model_json)},
                     {"pacing", record->pacing}};
  return services.sessions->create_session(body, actor);
}

}  // namespace bead::server
