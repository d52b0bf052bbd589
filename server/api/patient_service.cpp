#include "server/api/patient_service.hpp"

#include "server/api/patient_access.hpp"
#include "server/api/plan_preview.hpp"
#include "server/api/reach_calibrations.hpp"
#include "server/json/clinical_scales.hpp"
#include "server/json/json_reader.hpp"
#include "server/json/patient_input.hpp"
#include "server/json/plan_json.hpp"
#include "server/json/record_json.hpp"

namespace bead::server {
namespace {

using engine::Error;
using engine::Result;
using nlohmann::json;

// The patient as the API shows it, or the store's error.
Result<json> shown(const Result<db::PatientRecord>& patient) {
  if (!patient) return patient.error();
  return patient_json(*patient);
}

}  // namespace

engine::Status PatientService::check_patient_access(std::int64_t patient_id,
                                                    const Principal& actor) {
  auto patient = store_.with([&](db::Store& s) { return s.get_patient(patient_id); });
  if (!patient) return patient.error();
  return patient_visible(*patient, actor, "id");
}

Result<json> PatientService::create_patient(const json& body, const Principal& actor) {
  auto p = new_patient_from_json(body);
  if (!p) return p.error();
  if (actor.user_id > 0) p->owner_id = actor.user_id;
  return shown(store_.with([&](db::Store& s) { return s.create_patient(*p); }));
}

Result<json> PatientService::list_patients(const Principal& actor, const RouteParams& query) {
  auto filter = patient_filter_from_query(query);
  if (!filter) return filter.error();
  if (actor.role != "admin") filter->owner_id = actor.user_id;
  auto patients = store_.with([&](db::Store& s) { return s.list_patients(*filter); });
  if (!patients) return patients.error();
  json list = json::array();
  for (const auto& p : *patients) list.push_back(patient_json(p));
  return json{{"patients", list}};
}

Result<json> PatientService::get_patient(std::int64_t id) {
  return shown(store_.with([&](db::Store& s) { return s.get_patient(id); }));
}

Result<json> PatientService::update_patient(std::int64_t id, const json& body) {
  auto update = patient_update_from_json(body);
  if (!update) return update.error();
  return shown(store_.with([&](db::Store& s) { return s.update_patient(id, *update); }));
}

Result<json> PatientService::set_patient_disabled(std::int64_t id, bool disabled) {
  return shown(store_.with([&](db::Store& s) { return s.set_patient_disabled(id, disabled); }));
}

Result<json> PatientService::add_score(std::int64_t patient_id, const json& body,
                                       const Principal& actor) {
  auto score = clinical_score_from_json(body);
  if (!score) return score.error();
  score->patient_id = patient_id;
  if (actor.user_id > 0) score->recorded_by = actor.user_id;
  auto added = store_.with([&](db::Store& s) { return s.add_clinical_score(*score); });
  if (!added) return added.error();
  return clinical_score_json(*added);
}

Result<json> PatientService::list_scores(std::int64_t patient_id) {
  auto scores = store_.with([&](db::Store& s) { return s.list_clinical_scores(patient_id); });
  if (!scores) return scores.error();
  json list = json::array();
  for (const auto& c : *scores) list.push_back(clinical_score_json(c));
  return json{{"scales", clinical_scales_json()}, {"scores", std::move(list)}};
}

engine::Status PatientService::delete_score(std::int64_t patient_id, std::int64_t score_id) {
  return store_.with([&](db::Store& s) { return s.delete_clinical_score(patient_id, score_id); });
}

Result<json> PatientService::save_plan(std::int64_t patient_id, const json& body) {
  JsonReader r(body, "");
  r.only({"name", "plan"});
  db::NewPlan n;
  n.patient_id = patient_id;
  n.name = r.string("name", std::nullopt, 100, true);
  if (!r.ok()) return *r.error();
  if (!r.has("plan")) return Error{engine::ErrorCode::missing_field, "plan is required", "plan"};
  // Fitted to the patient and stored so; checked (every path sampled) without the store's lock.
  auto framed = frame_plan_for_patient(store_, patient_id, body.at("plan"), "plan");
  if (!framed) return framed.error();
  auto loaded = load_plan_json(framed->plan, "plan", plans_.robot());
  if (!loaded) return loaded.error();
  n.spec_json = dump_json(plan_to_json(loaded->plan));
  auto created = store_.with([&](db::Store& s) { return s.create_plan(n); });
  if (!created) return created.error();
  json saved = saved_plan_json(*created, &loaded->schedule);
  saved["fitted"] = fitted_json(*framed);
  plans_.put(created->id, std::move(*loaded));
  return saved;
}

Result<json> PatientService::list_plans(std::int64_t patient_id) {
  auto records = store_.with([&](db::Store& s) { return s.list_plans(patient_id); });
  if (!records) return records.error();
  json list = json::array();
  for (const auto& p : *records)
    list.push_back(saved_plan_json(p, schedule_of(plans_.get(p.id, p.spec_json))));
  return json{{"plans", list}};
}

Result<json> PatientService::preview_plan(const json& body, const Principal& actor) {
  if (!body.is_object() || !body.contains("plan"))
    return plan_preview(body, plans_.robot());  // its error
  std::optional<FramedPlan> framed;
  if (body.contains("patient_id")) {
    JsonReader r(body, "");
    const auto patient_id = r.integer("patient_id", std::nullopt, 1, (1LL << 62));
    if (!r.ok()) return *r.error();
    if (auto ok = check_patient_access(patient_id, actor); !ok)
      return Error{ok.error().code, ok.error().message, "patient_id"};
    auto f = frame_plan_for_patient(store_, patient_id, body.at("plan"), "plan");
    if (!f) return f.error();
    framed = std::move(*f);
  } else {
    // No patient: places relative to the reach are shown for a reach as wide as the robot's.
    auto f = frame_plan_for_robot(body.at("plan"), "plan", plans_.robot());
    if (!f) return f.error();
    framed = std::move(*f);
  }
  json fitted_body = body;
  fitted_body["plan"] = framed->plan;
  fitted_body.erase("patient_id");
  auto preview = plan_preview(fitted_body, plans_.robot());
  if (!preview) return preview;
  (*preview)["fitted"] = fitted_json(*framed);
  return preview;
}

}  // namespace bead::server
