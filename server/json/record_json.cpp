#include "server/json/record_json.hpp"

#include <string>

#include "server/json/json_reader.hpp"
#include "server/json/plan_json.hpp"
#include "server/json/telemetry_frames.hpp"

namespace bead::server {

using nlohmann::json;

namespace {

json optional_json(const std::optional<std::string>& v) {
  return v ? json(*v) : json(nullptr);
}

}  // namespace

json patient_json(const db::PatientRecord& p) {
  return {{"id", p.id},
          {"display_name", p.display_name},
          {"birth_year", p.birth_year ? json(*p.birth_year) : json(nullptr)},
          {"affected_side", p.affected_side},
          {"notes", p.notes},
          {"created_at", p.created_at},
          {"owner_id", p.owner_id ? json(*p.owner_id) : json(nullptr)},
          {"disabled", p.disabled_at.has_value()},
          {"disabled_at", optional_json(p.disabled_at)},
          {"diagnosis", p.diagnosis},
          {"onset_date", optional_json(p.onset_date)},
          {"dominant_hand", p.dominant_hand}};
}

json user_json(const db::UserRecord& user) {
  return {{"id", user.id},
          {"username", user.username},
          {"role", user.role},
          {"disabled", user.disabled},
          {"created_at", user.created_at},
          {"password_changed_at", user.password_changed_at}};
}

json audit_entry_json(const db::AuditEntry& e) {
  return {{"id", e.id},
          {"at", e.at},
          {"user_id", e.user_id ? json(*e.user_id) : json(nullptr)},
          {"username", e.username},
          {"action", e.action},
          {"resource", e.resource},
          {"remote_address", e.remote_address},
          {"status", e.status}};
}

json session_summary_json(const db::SessionRecord& s) {
  json j = {{"id", s.id},
            {"patient_id", s.patient_id},
            {"plan_id", s.plan_id},
            {"plan_name", optional_json(s.plan_name)},
            {"state", std::string(to_string(s.state))},
            {"pacing", s.pacing},
            {"plan", json::parse(s.plan_json, nullptr, false)},
            {"patient_model", json::parse(s.patient_model_json, nullptr, false)},
            {"created_at", s.created_at},
            {"started_at", optional_json(s.started_at)},
            {"ended_at", optional_json(s.ended_at)},
            {"t_s", s.end_t_s.value_or(0.0)},
            {"trials_completed", s.trials_completed},
            {"trials_total", s.trials_total},
            {"duration_s", s.duration_s ? json(*s.duration_s) : json(nullptr)},
            {"created_by", s.created_by ? json(*s.created_by) : json(nullptr)},
            {"created_by_username", optional_json(s.created_by_username)},
            {"active_s", s.active_s ? json(*s.active_s) : json(nullptr)},
            {"notes", s.notes},
            {"reaches_done", s.reaches_done},
            {"reaches_reached", s.reaches_reached},
            {"mean_assistance_ratio",
             s.mean_assistance_ratio ? json(*s.mean_assistance_ratio) : json(nullptr)}};
  if (s.pacing == "realtime") j["deadline_misses"] = s.deadline_misses;
  return j;
}

json stored_session_json(const db::SessionRecord& s, const engine::MovementSchedule* schedule) {
  json j = session_summary_json(s);
  json movements = json::array();
  if (schedule)
    for (const auto& m : schedule->movements) movements.push_back(movement_to_json(m));
  j["duration_s"] = schedule ? schedule->duration_s : s.duration_s.value_or(0.0);
  j["movements"] = std::move(movements);
  return j;
}

json saved_plan_json(const db::PlanRecord& p, const engine::MovementSchedule* schedule) {
  return {{"id", p.id},
          {"patient_id", p.patient_id},
          {"name", optional_json(p.name)},
          {"plan", json::parse(p.spec_json, nullptr, false)},
          {"created_at", p.created_at},
          {"trials_total", schedule ? schedule->movements.size() : 0},
          {"duration_s", schedule ? schedule->duration_s : 0.0}};
}

json trial_row_json(const db::TrialRow& row) {
  json t = trial_to_json(row.trial);
  t["metrics"] = json::parse(row.metrics_json, nullptr, false);
  t["analysis_version"] = row.analysis_version;
  return t;
}

json event_row_json(const db::EventRow& row) {
  json e = event_to_json(engine::SessionEvent{
      row.t_s, row.kind, row.state.value_or(engine::SessionState::created), row.value});
  e["state"] = row.state ? json(std::string(to_string(*row.state))) : json(nullptr);
  e["created_at"] = row.created_at;
  if (row.by_username) e["by"] = *row.by_username;
  return e;
}

}  // namespace bead::server
