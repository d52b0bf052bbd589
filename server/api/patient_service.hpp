#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>

#include "engine/core/result.hpp"
#include "server/api/shared_store.hpp"
#include "server/http/authenticator.hpp"
#include "server/http/router.hpp"
#include "server/json/plan_cache.hpp"

namespace bead::server {

// Patients and their saved plans in the store, and plan previews for this server's robot. Every
// method may wait for the database (the work pool calls them) and returns JSON as docs/api.md
// shows it, or an Error whose code the routes map to a status.
class PatientService {
 public:
  PatientService(SharedStore& store, PlanCache& plans) : store_(store), plans_(plans) {}

  // Who may see a patient: admins every one, a therapist those they own; "not_found" (as for
  // an id that does not exist) otherwise.
  engine::Status check_patient_access(std::int64_t patient_id, const Principal& actor);

  // The patient is owned by `actor` (none for user_id 0); the list holds what actor may see,
  // filtered by the query (?q, ?include_disabled: server/json/patient_input.hpp).
  engine::Result<nlohmann::json> create_patient(const nlohmann::json& body, const Principal& actor);
  engine::Result<nlohmann::json> list_patients(const Principal& actor, const RouteParams& query);
  engine::Result<nlohmann::json> get_patient(std::int64_t id);
  // PATCH: any non-empty subset of the fields of create_patient, checked the same way.
  engine::Result<nlohmann::json> update_patient(std::int64_t id, const nlohmann::json& body);
  // A disabled patient keeps every record but is left out of the list by default and gets no
  // new sessions ("patient_disabled").
  engine::Result<nlohmann::json> set_patient_disabled(std::int64_t id, bool disabled);

  // Dated clinical scale scores (server/json/clinical_scales.hpp), recorded by `actor`; the list
  // answers {"scales", "scores"} (by date). delete: "not_found" unless the score is the patient's.
  engine::Result<nlohmann::json> add_score(std::int64_t patient_id, const nlohmann::json& body,
                                           const Principal& actor);
  engine::Result<nlohmann::json> list_scores(std::int64_t patient_id);
  engine::Status delete_score(std::int64_t patient_id, std::int64_t score_id);

  // Saved plans of a patient: {"name", "plan"} checked as POST /api/sessions checks a plan.
  engine::Result<nlohmann::json> save_plan(std::int64_t patient_id, const nlohmann::json& body);
  engine::Result<nlohmann::json> list_plans(std::int64_t patient_id);
  // POST /api/plans/preview (server/api/plan_preview.hpp) with this server's robot; with a
  // "patient_id" the plan is fitted to that patient (server/api/reach_calibrations.hpp), without
  // one places relative to the reach are resolved against the robot's whole reach.
  engine::Result<nlohmann::json> preview_plan(const nlohmann::json& body, const Principal& actor);

 private:
  SharedStore& store_;
  PlanCache& plans_;
};

}  // namespace bead::server
