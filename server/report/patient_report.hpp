// The printable patient report (docs/api.md "Reports"): the patient's record, their sessions, their
// clinical scale scores, and the progress of the key metrics over sessions by date (the medians
// of GET /api/patients/{id}/progress, each therapy mode apart) as inline SVG charts.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace bead::server {

// `patient` as GET /api/patients/{id}, `sessions` the array of GET .../sessions (newest first),
// `progress` the object of GET .../progress, `scores` the object of GET .../scores.
std::string patient_report_html(const nlohmann::json& patient, const nlohmann::json& sessions,
                                const nlohmann::json& progress, const nlohmann::json& scores);

}  // namespace bead::server
