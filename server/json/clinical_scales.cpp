#include "server/json/clinical_scales.hpp"

#include <cmath>
#include <string>

#include "engine/core/quoted_list.hpp"
#include "server/json/json_reader.hpp"

namespace bead::server {
namespace {

using nlohmann::json;

constexpr std::size_t kMaxScoreNotesCharacters = 500;

std::vector<std::string_view> scale_ids() {
  std::vector<std::string_view> ids;
  for (const auto& s : clinical_scales()) ids.push_back(s.id);
  return ids;
}

}  // namespace

const std::vector<ClinicalScale>& clinical_scales() {
  static const std::vector<ClinicalScale> kScales = {
      {"fm_ue",
       "Fugl-Meyer Assessment, upper extremity (motor)",
       "FMA-UE",
       "points",
       "higher is better",
       0,
       66,
       {},
       "",
       {}},
      {"arat", "Action Research Arm Test", "ARAT", "points", "higher is better", 0, 57, {}, "", {}},
      {"mas",
       "Modified Ashworth Scale",
       "MAS",
       "",
       "lower is less spastic",
       0,
       4,
       {{"0", 0.0}, {"1", 1.0}, {"1+", 1.5}, {"2", 2.0}, {"3", 3.0}, {"4", 4.0}},
       "muscle group",
       {{"shoulder_adductors", "Shoulder adductors"},
        {"elbow_flexors", "Elbow flexors"},
        {"elbow_extensors", "Elbow extensors"},
        {"wrist_flexors", "Wrist flexors"},
        {"wrist_extensors", "Wrist extensors"},
        {"finger_flexors", "Finger flexors"}}},
      {"bbt",
       "Box and Block Test",
       "BBT",
       "blocks",
       "higher is better",
       0,
       150,
       {},
       "hand",
       {{"affected", "Affected hand"}, {"unaffected", "Unaffected hand"}}},
  };
  return kScales;
}

const ClinicalScale* find_clinical_scale(std::string_view id) {
  for (const auto& s : clinical_scales())
    if (s.id == id) return &s;
  return nullptr;
}

engine::Result<db::NewClinicalScore> clinical_score_from_json(const json& body) {
  JsonReader r(body, "");
  r.only({"scale", "assessed_on", "score", "grade", "part", "notes"});
  db::NewClinicalScore n;
  n.scale = r.one_of("scale", std::nullopt, scale_ids());
  n.assessed_on = r.date("assessed_on", std::nullopt);
  n.notes = r.string("notes", "", kMaxScoreNotesCharacters);
  if (!r.ok()) return *r.error();
  const ClinicalScale& scale = *find_clinical_scale(n.scale);
  const std::string named = std::string(scale.abbreviation);

  if (scale.parts.empty()) {
    if (r.has("part"))
      r.fail("part", engine::ErrorCode::unknown_field, "is not taken by the " + named);
  } else {
    std::vector<std::string_view> ids;
    for (const auto& p : scale.parts) ids.push_back(p.id);
    if (!r.has("part"))
      r.fail("part", engine::ErrorCode::missing_field,
             "is required for the " + named + ": the " + std::string(scale.part_label) +
                 " scored, " + engine::quoted_list(ids));
    else
      n.part = r.one_of("part", std::nullopt, ids);
  }

  const char* given = scale.grades.empty() ? "score" : "grade";
  const char* other = scale.grades.empty() ? "grade" : "score";
  if (r.has(other))
    r.fail(other, engine::ErrorCode::unknown_field,
           std::string("is not taken by the ") + named + "; give " + given);
  if (!r.ok()) return *r.error();
  if (scale.grades.empty()) {
    n.score =
        static_cast<double>(r.integer("score", std::nullopt, static_cast<long long>(scale.min),
                                      static_cast<long long>(scale.max)));
  } else {
    std::vector<std::string_view> names;
    for (const auto& g : scale.grades) names.push_back(g.name);
    const std::string grade = r.one_of("grade", std::nullopt, names);
    for (const auto& g : scale.grades)
      if (g.name == grade) n.score = g.value;
  }
  if (!r.ok()) return *r.error();
  return n;
}

json clinical_score_json(const db::ClinicalScoreRecord& c) {
  json j = {{"id", c.id},
            {"patient_id", c.patient_id},
            {"scale", c.scale},
            {"assessed_on", c.assessed_on},
            {"part", c.part ? json(*c.part) : json(nullptr)},
            {"score", c.score},
            {"notes", c.notes},
            {"recorded_by", c.recorded_by ? json(*c.recorded_by) : json(nullptr)},
            {"recorded_by_username",
             c.recorded_by_username ? json(*c.recorded_by_username) : json(nullptr)},
            {"created_at", c.created_at}};
  if (const ClinicalScale* scale = find_clinical_scale(c.scale))
    for (const auto& g : scale->grades)
      if (std::abs(g.value - c.score) < 1e-9) j["grade"] = g.name;
  return j;
}

json clinical_scales_json() {
  json list = json::array();
  for (const auto& s : clinical_scales()) {
    json scale = {{"id", s.id},      {"label", s.label},   {"abbreviation", s.abbreviation},
                  {"unit", s.unit},  {"better", s.better}, {"minimum", s.min},
                  {"maximum", s.max}};
    if (!s.grades.empty()) {
      json grades = json::array();
      for (const auto& g : s.grades) grades.push_back({{"name", g.name}, {"value", g.value}});
      scale["grades"] = grades;
    }
    if (!s.parts.empty()) {
      json parts = json::array();
      for (const auto& p : s.parts) parts.push_back({{"id", p.id}, {"label", p.label}});
      scale["part_label"] = s.part_label;
      scale["parts"] = parts;
    }
    list.push_back(std::move(scale));
  }
  return list;
}

}  // namespace bead::server
