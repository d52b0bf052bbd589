// The printable patient report (docs/api.md "Reports"): the patient, their sessions, and the
// progress of the key metrics over sessions (the medians of GET /api/patients/{id}/progress)
// as inline SVG charts.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace bead::server {

// `patient` as GET /api/patients/{id}, `sessions` the array of GET .../sessions (newest first),
// `progress` the object of GET .../progress.
std::string patient_report_html(const nlohmann::json& patient, const nlohmann::json& sessions,
                                const nlohmann::json& progress);

}  // namespace bead::server
