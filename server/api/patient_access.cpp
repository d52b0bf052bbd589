#include "server/api/patient_access.hpp"

namespace bead::server {

engine::Status patient_visible(const db::PatientRecord& patient, const Principal& actor,
                               const std::string& field) {
  if (actor.role == "admin") return engine::Ok{};
  if (patient.owner_id && *patient.owner_id == actor.user_id) return engine::Ok{};
  return engine::Error{engine::ErrorCode::not_found,
                       "patient " + std::to_string(patient.id) + " does not exist", field};
}

}  // namespace bead::server
