#include "server/json/exercise_presets_json.hpp"

#include <string>

#include "server/http/http_types.hpp"
#include "server/json/json_reader.hpp"

namespace bead::server {
namespace {

using nlohmann::json;

std::string_view goal_label(std::string_view goal) {
  for (const auto& g : kPresetGoals)
    if (g.name == goal) return g.label;
  return goal;
}

}  // namespace

json preset_goals_json() {
  json list = json::array();
  for (const auto& g : kPresetGoals) list.push_back({{"name", g.name}, {"label", g.label}});
  return list;
}

json exercise_preset_json(const db::ExercisePresetRecord& p) {
  json exercise = json::parse(p.exercise_json, nullptr, false);
  return {
      {"id", p.id},
      {"key", p.key},
      {"version", p.version},
      {"name", p.name},
      {"goal", p.goal},
      {"goal_label", goal_label(p.goal)},
      {"purpose", p.purpose},
      {"shipped", p.shipped},
      {"read_only", p.shipped},
      {"created_by_username", p.created_by_username ? json(*p.created_by_username) : json(nullptr)},
      {"created_at", p.created_at},
      {"exercise", exercise.is_discarded() ? json(nullptr) : std::move(exercise)},
      {"picture", "/api/presets/" + std::to_string(p.id) + "/picture.svg"}};
}

engine::Result<db::NewExercisePreset> new_preset_from_json(const json& body) {
  JsonReader r(body, "");
  r.only({"name", "goal", "purpose", "exercise"});
  db::NewExercisePreset p;
  p.name = r.string("name", std::nullopt, 100, true);
  std::string goals;
  for (const auto& g : kPresetGoals) goals += (goals.empty() ? "" : ", ") + std::string(g.name);
  p.goal = r.string("goal", std::nullopt, 40, true);
  if (r.ok()) {
    bool known = false;
    for (const auto& g : kPresetGoals) known = known || g.name == p.goal;
    if (!known) {
      r.fail("goal", engine::ErrorCode::invalid_field,
             "must be one of " + goals + " (got \"" + p.goal + "\")");
    }
  }
  p.purpose = r.string("purpose", "", 500, false);
  if (!r.ok()) return *r.error();
  if (!body.contains("exercise") || !body.at("exercise").is_object()) {
    return engine::Error{engine::ErrorCode::missing_field,
                         "exercise is required: one exercise of a plan (docs/api.md \"Plans\")",
                         "exercise"};
  }
  p.exercise_json = dump_json(body.at("exercise"));
  return p;
}

}  // namespace bead::server
