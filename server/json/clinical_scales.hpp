// The clinical scales a patient's record keeps dated scores of (docs/api.md "Clinical scores"):
// one table of each scale's name, range or grades, and the parts it is scored by, from which
// the reader checks a score, the writer shows it and GET …/scores lists the scales.
#pragma once

#include <nlohmann/json.hpp>
#include <string_view>
#include <vector>

#include "db/store.hpp"
#include "engine/core/result.hpp"

namespace bead::server {

struct ScaleGrade {
  std::string_view name;  // as therapists write it ("1+")
  double value;           // as stored and charted (1+ as 1.5, the usual coding)
};

struct ScalePart {
  std::string_view id;
  std::string_view label;
};

struct ClinicalScale {
  std::string_view id;
  std::string_view label;
  std::string_view abbreviation;
  std::string_view unit;    // what a score counts ("points", "blocks"); empty for grades
  std::string_view better;  // which way is better, in words
  double min = 0.0;         // whole numbers min..max, unless the scale has grades
  double max = 0.0;
  std::vector<ScaleGrade> grades;
  std::string_view part_label;  // what `part` names ("muscle group"); empty: no parts
  std::vector<ScalePart> parts;
};

const std::vector<ClinicalScale>& clinical_scales();
const ClinicalScale* find_clinical_scale(std::string_view id);

// The body of POST /api/patients/{id}/scores: {"scale", "assessed_on", "score" (whole number) or
// "grade" (a graded scale's), "part" (a scale scored by part), "notes"}. Errors name the field.
engine::Result<db::NewClinicalScore> clinical_score_from_json(const nlohmann::json& body);

nlohmann::json clinical_score_json(const db::ClinicalScoreRecord& score);
nlohmann::json clinical_scales_json();

}  // namespace bead::server
