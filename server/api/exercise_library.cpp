#include "server/api/exercise_library.hpp"

#include <map>

#include "server/api/reach_calibrations.hpp"
#include "server/http/http_types.hpp"
#include "server/json/exercise_presets_json.hpp"
#include "server/json/json_reader.hpp"
#include "server/json/plan_frame.hpp"
#include "server/json/plan_json.hpp"
#include "server/report/plan_picture.hpp"

namespace bead::server {
namespace {

using engine::Error;
using engine::Result;
using nlohmann::json;

json plan_of(const json& exercise) {
  return {{"exercises", json::array({exercise})}};
}

// The exercise as a plan fitted to the robot's whole reach, loaded; errors under `path`.
Result<engine::LoadedPlan> load_for_nominal_reach(const json& exercise, const std::string& path,
                                                  const engine::RobotConfig& robot) {
  auto framed = frame_plan_for_robot(plan_of(exercise), path, robot);
  if (!framed) return framed.error();
  return load_plan_json(framed->plan, path, robot);
}

// The plan around a preset's one exercise is not the client's: the error names the exercise's
// own field ("exercise.targets[0]", not "exercise.exercises[0].targets[0]").
Error preset_error(Error e) {
  const std::string wrapped = "exercise.exercises[0]";
  for (std::string* text : {&e.field, &e.message}) {
    for (std::size_t at = text->find(wrapped); at != std::string::npos; at = text->find(wrapped))
      text->replace(at, wrapped.size(), "exercise");
  }
  return e;
}

bool may_see(const db::ExercisePresetRecord& p, const Principal& actor) {
  return p.shipped || actor.role == "admin" || (p.created_by && *p.created_by == actor.user_id);
}

Result<db::ExercisePresetRecord> visible_preset(SharedStore& store, std::int64_t id,
                                                const Principal& actor) {
  auto preset = store.with([&](db::Store& s) { return s.get_exercise_preset(id); });
  if (!preset) return preset.error();
  if (!may_see(*preset, actor)) {
    return Error{engine::ErrorCode::not_found,
                 "exercise preset " + std::to_string(id) + " does not exist", "id"};
  }
  return preset;
}

}  // namespace

engine::Status store_shipped_presets(SharedStore& store, const engine::RobotConfig& robot) {
  const json library = json::parse(shipped_presets_text(), nullptr, false);
  if (!library.is_object() || !library.contains("presets") || !library["presets"].is_array())
    return Error{engine::ErrorCode::internal_error, "presets/shipped.json is not a preset list",
                 ""};
  // What is stored already is not checked again (its plan laid out at every start).
  auto stored = store.with([](db::Store& s) { return s.list_exercise_presets(std::nullopt); });
  if (!stored) return stored.error();
  std::map<std::string, std::int64_t> newest;
  for (const auto& r : *stored)
    if (r.shipped) newest[r.key] = r.version;
  for (const json& p : library["presets"]) {
    const std::string key = p.value("key", "");
    const std::string at = "presets/shipped.json preset \"" + key + "\"";
    if (auto it = newest.find(key); it != newest.end() && it->second >= p.value("version", 0))
      continue;
    if (key.empty() || !p.contains("exercise") || !p.contains("version"))
      return Error{engine::ErrorCode::internal_error,
                   at + " needs a key, a version and an exercise", ""};
    if (auto loaded = load_for_nominal_reach(p["exercise"], "exercise", robot); !loaded) {
      return Error{engine::ErrorCode::internal_error,
                   at + ": " + loaded.error().field + " " + loaded.error().message, ""};
    }
    db::NewExercisePreset n;
    n.key = key;
    n.name = p.value("name", key);
    n.goal = p.value("goal", "");
    n.purpose = p.value("purpose", "");
    n.exercise_json = dump_json(p["exercise"]);
    n.shipped = true;
    auto added = store.with(
        [&](db::Store& s) { return s.add_shipped_exercise_preset(n, p["version"].get<int>()); });
    if (!added) return added.error();
  }
  return engine::Ok{};
}

Result<json> list_exercise_presets(SharedStore& store, const Principal& actor) {
  std::optional<std::int64_t> of;
  if (actor.role != "admin") of = actor.user_id;
  auto presets = store.with([&](db::Store& s) { return s.list_exercise_presets(of); });
  if (!presets) return presets.error();
  json list = json::array();
  for (const auto& p : *presets) list.push_back(exercise_preset_json(p));
  return json{{"goals", preset_goals_json()}, {"presets", std::move(list)}};
}

Result<json> get_exercise_preset(SharedStore& store, std::int64_t id, const Principal& actor) {
  auto preset = visible_preset(store, id, actor);
  if (!preset) return preset.error();
  return exercise_preset_json(*preset);
}

Result<json> save_exercise_preset(SharedStore& store, const json& body, const Principal& actor,
                                  const engine::RobotConfig& robot) {
  auto n = new_preset_from_json(body);
  if (!n) return n.error();
  if (auto loaded = load_for_nominal_reach(body.at("exercise"), "exercise", robot); !loaded)
    return preset_error(loaded.error());
  std::string lowered;
  for (const char c : n->name)
    lowered += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  n->key = "user" + std::to_string(actor.user_id) + ":" + lowered;
  if (actor.user_id > 0) n->created_by = actor.user_id;
  auto saved = store.with([&](db::Store& s) { return s.add_exercise_preset(*n); });
  if (!saved) return saved.error();
  return exercise_preset_json(*saved);
}

Result<std::string> exercise_preset_picture(SharedStore& store, std::int64_t id,
                                            std::optional<std::int64_t> patient_id,
                                            const Principal& actor,
                                            const engine::RobotConfig& robot) {
  auto preset = visible_preset(store, id, actor);
  if (!preset) return preset.error();
  const json exercise = json::parse(preset->exercise_json, nullptr, false);
  auto framed = patient_id
                    ? frame_plan_for_patient(store, *patient_id, plan_of(exercise), "exercise")
                    : frame_plan_for_robot(plan_of(exercise), "exercise", robot);
  if (!framed) return preset_error(framed.error());
  auto loaded = load_plan_json(framed->plan, "exercise", robot);
  if (!loaded) return preset_error(loaded.error());
  const engine::ReachWorkspace* reach =
      framed->calibrated && framed->reach ? &*framed->reach : nullptr;
  return plan_picture_svg(loaded->schedule, reach, preset->name);
}

}  // namespace bead::server
