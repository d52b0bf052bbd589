#include "server/json/plan_json.hpp"

#include <algorithm>
#include <optional>
#include <utility>
#include <vector>

#include "engine/core/number_text.hpp"
#include "engine/therapy/plan_check.hpp"
#include "server/json/json_reader.hpp"
#include "server/json/plan_schema.hpp"
#include "server/json/trajectory_json.hpp"
#include "server/json/value_excerpt.hpp"

namespace bead::server {
namespace {

using engine::Exercise;
using engine::ExerciseKind;
using engine::number_text;
using engine::TherapyMode;

const PlanField& exercise_field(std::string_view name) {
  for (const PlanField& f : exercise_fields())
    if (f.name == name) return f;
  return exercise_fields().front();
}

std::vector<std::string_view> names_of(const std::vector<PlanField>& fields) {
  std::vector<std::string_view> names;
  for (const PlanField& f : fields) names.push_back(f.name);
  return names;
}

template <class Enum, std::size_t N>
std::vector<std::string_view> enum_names(const Enum (&values)[N]) {
  std::vector<std::string_view> names;
  for (Enum v : values) names.push_back(engine::to_string(v));
  return names;
}

// A number field whose range starts above 0 says why when given 0 or less.
bool refuse_not_above_zero(JsonReader& r, const PlanField& f) {
  if (f.lower_limit_note.empty() || !r.ok() || !r.has(f.name)) return false;
  const nlohmann::json& v = r.object().at(std::string(f.name));
  if (!v.is_number() || v.get<double>() > 0.0) return false;
  r.fail(r.field(f.name), engine::ErrorCode::invalid_field,
         "must be greater than 0 " + std::string(f.unit) + " (got " + v.dump() +
             "): " + std::string(f.lower_limit_note));
  return true;
}

// Reads a number, integer, boolean or point field into its member of `owner`; a field not
// given keeps the member's value (the default). False for a field of another kind.
template <class Owner>
bool read_member(JsonReader& r, const PlanField& f, Owner& owner) {
  const bool required = f.required;
  if (auto m = member_as<double Owner::*>(f)) {
    if (refuse_not_above_zero(r, f)) return true;
    owner.*(*m) =
        r.number(f.name, required ? std::nullopt : std::optional(owner.*(*m)), f.min, f.max);
    return true;
  }
  if (auto m = member_as<int Owner::*>(f)) {
    owner.*(*m) = static_cast<int>(
        r.integer(f.name, required ? std::nullopt : std::optional<long long>(owner.*(*m)),
                  static_cast<long long>(f.min), static_cast<long long>(f.max)));
    return true;
  }
  if (auto m = member_as<bool Owner::*>(f)) {
    owner.*(*m) = r.boolean(f.name, required ? std::nullopt : std::optional(owner.*(*m)));
    return true;
  }
  if (auto m = member_as<Eigen::Vector3d Owner::*>(f)) {
    owner.*(*m) = r.point(f.name, required ? std::nullopt : std::optional(owner.*(*m)));
    return true;
  }
  return false;
}

template <class Owner>
void write_member(nlohmann::json& j, const PlanField& f, const Owner& owner) {
  if (auto m = member_as<double Owner::*>(f)) j[std::string(f.name)] = owner.*(*m);
  if (auto m = member_as<int Owner::*>(f)) j[std::string(f.name)] = owner.*(*m);
  if (auto m = member_as<bool Owner::*>(f)) j[std::string(f.name)] = owner.*(*m);
  if (auto m = member_as<Eigen::Vector3d Owner::*>(f))
    j[std::string(f.name)] = point_to_json(owner.*(*m));
}

template <class Owner>
nlohmann::json object_to_json(const std::vector<PlanField>& fields, const Owner& owner) {
  nlohmann::json j = nlohmann::json::object();
  for (const PlanField& f : fields) write_member(j, f, owner);
  return j;
}

bool is_scalar(const PlanField& f) {
  return f.type == PlanFieldType::number || f.type == PlanFieldType::integer ||
         f.type == PlanFieldType::boolean;
}

std::string exercise_text(ExerciseKind kind, TherapyMode mode) {
  return std::string(mode == TherapyMode::passive ? "a " : "an ") +
         std::string(engine::to_string(mode)) + " " + std::string(engine::to_string(kind)) +
         " exercise";
}

// Like JsonReader::only, saying which kind and mode the fields are those of.
void only_fields(JsonReader& r, ExerciseKind kind, TherapyMode mode) {
  if (!r.ok()) return;
  std::vector<std::string_view> known;
  for (const PlanField& f : exercise_fields())
    if (takes_field(f, kind, mode)) known.push_back(f.name);
  for (const auto& [key, value] : r.object().items()) {
    if (std::find(known.begin(), known.end(), key) != known.end()) continue;
    std::string what = exercise_text(kind, mode);
    for (const PlanField& f : exercise_fields()) {
      if (f.name == key && !f.for_whom.empty()) {
        what += "; " + key + " is for " + std::string(f.for_whom);
        break;
      }
    }
    std::string list;
    for (std::string_view k : known) list += (list.empty() ? "" : ", ") + std::string(k);
    r.fail(r.field(excerpt(key)), engine::ErrorCode::unknown_field,
           "is not a field of " + what + " (known: " + list + ")");
    return;
  }
}

// Reads a list of points [x, y, z]; a list shorter than the field's minimum says why.
void read_points(JsonReader& r, const PlanField& f, std::vector<Eigen::Vector3d>& out) {
  const auto min = static_cast<std::size_t>(f.min);
  const auto max = static_cast<std::size_t>(f.max);
  if (!f.lower_limit_note.empty() && r.has(f.name)) {
    const nlohmann::json& v = r.object().at(std::string(f.name));
    if (v.is_array() && v.size() < min) {
      r.fail(r.field(f.name), engine::ErrorCode::invalid_field,
             "must have " + std::to_string(min) + " to " + std::to_string(max) + " entries: " +
                 std::string(f.lower_limit_note) + " (got " + std::to_string(v.size()) + ")");
      return;
    }
  }
  const nlohmann::json& list = r.array(f.name, min, max);
  for (std::size_t i = 0; r.ok() && i < list.size(); ++i) {
    const auto p = point_from_json(list[i]);
    if (!p) {
      r.fail(index_field(r.field(f.name), i), engine::ErrorCode::invalid_field,
             "must be an array of three numbers [x, y, z] in metres");
      return;
    }
    out.push_back(*p);
  }
}

// A superposition's later movements: `parts`, or target switching (Flash and Henis), which is
// read as its one part. `new_target` is set for the switch.
void read_superposition(JsonReader& r, Exercise& e, std::optional<Eigen::Vector3d>& new_target) {
  const bool switching = r.has("switch_at_s") || r.has("new_target");
  if (!r.ok()) return;
  if (switching && r.has("parts")) {
    r.fail(r.field("parts"), engine::ErrorCode::invalid_field,
           "cannot be combined with switch_at_s and new_target: give either the parts or the "
           "target switch");
    return;
  }
  if (switching) {
    // At switch_at_s the hand is sent on to new_target by a second minimum-jerk displacement of
    // the same duration.
    for (const auto& [have, need] :
         {std::pair{"switch_at_s", "new_target"}, std::pair{"new_target", "switch_at_s"}}) {
      if (r.has(have) && !r.has(need)) {
        r.fail(r.field(need), engine::ErrorCode::missing_field,
               std::string("is required with ") + have +
                   " (target switching: at switch_at_s the hand is sent on to new_target)");
        return;
      }
    }
    const PlanField& at = exercise_field("switch_at_s");
    const double switch_at_s = r.number(at.name, std::nullopt, at.min, at.max);
    const Eigen::Vector3d to = r.point("new_target", std::nullopt);
    if (!r.ok()) return;
    if (!(switch_at_s > 0.0 && switch_at_s < e.duration_s)) {
      r.fail(r.field("switch_at_s"), engine::ErrorCode::invalid_field,
             "must be after 0 s and before duration_s (" + number_text(e.duration_s) +
                 " s): the target switches during the first movement (got " +
                 number_text(switch_at_s) + ")");
      return;
    }
    e.parts = {{to - e.targets.front(), switch_at_s, e.duration_s}};
    new_target = to;
    return;
  }
  if (!r.has("parts")) {
    r.fail(r.field("parts"), engine::ErrorCode::missing_field,
           "is required: a superposition needs either parts or switch_at_s with new_target");
    return;
  }
  const PlanField& field = exercise_field("parts");
  const nlohmann::json& parts =
      r.array(field.name, static_cast<std::size_t>(field.min), static_cast<std::size_t>(field.max));
  for (std::size_t i = 0; r.ok() && i < parts.size(); ++i) {
    JsonReader pr(parts[i], index_field(r.field("parts"), i));
    pr.only(names_of(part_fields()));
    engine::SuperpositionPart part;
    part.duration_s = e.duration_s;  // unless the part gives its own
    for (const PlanField& f : part_fields()) read_member(pr, f, part);
    if (!pr.ok()) {
      r.adopt(*pr.error());
      return;
    }
    e.parts.push_back(part);
  }
}

void read_launch(JsonReader& r, Exercise& e) {
  if (!r.has("launch")) {
    r.fail(r.field("launch"), engine::ErrorCode::missing_field, "is required");
    return;
  }
  JsonReader lr(r.object().at("launch"), r.field("launch"));
  lr.only(names_of(launch_fields()));
  for (const PlanField& f : launch_fields()) read_member(lr, f, e.launch);
  if (!lr.ok()) r.adopt(*lr.error());
}

// An exercise's adaptation rule: absent, none.
void read_adaptation(JsonReader& r, const PlanField& field, Exercise& e) {
  if (!r.has(field.name)) return;
  JsonReader ar(r.object().at(std::string(field.name)), r.field(field.name));
  std::vector<std::string_view> known = names_of(adaptation_fields());
  known.insert(known.begin(), "kind");
  ar.only(known);
  ar.one_of("kind", std::nullopt, {kAdaptationKind});
  engine::AssistAsNeeded rule;
  for (const PlanField& f : adaptation_fields()) read_member(ar, f, rule);
  if (ar.ok() && rule.min_assistance > rule.max_assistance) {
    ar.fail(ar.field("max_assistance"), engine::ErrorCode::invalid_field,
            "must be at least min_assistance (" + number_text(rule.min_assistance) + ", got " +
                number_text(rule.max_assistance) + ")");
  }
  if (!ar.ok()) {
    r.adopt(*ar.error());
    return;
  }
  rule.enabled = true;
  e.adaptation = rule;
}

// The structured fields of an exercise: points, target lists, parts, the launch, the time map.
void read_structured(JsonReader& r, const PlanField& f, Exercise& e,
                     std::optional<Eigen::Vector3d>& new_target) {
  if (read_member(r, f, e)) return;
  if (member_as<FirstTarget>(f)) {
    e.targets = {r.point(f.name, std::nullopt)};
    return;
  }
  switch (f.type) {
    case PlanFieldType::points:
      read_points(r, f, e.targets);
      return;
    case PlanFieldType::parts:
      read_superposition(r, e, new_target);
      return;
    case PlanFieldType::launch:
      read_launch(r, e);
      return;
    case PlanFieldType::adaptation:
      read_adaptation(r, f, e);
      return;
    case PlanFieldType::time_map:
      e.time_map = engine::default_time_map(e.mode);
      if (r.ok() && r.has(f.name)) {
        auto map = time_map_from_json(r.object().at(std::string(f.name)), r.field(f.name));
        if (!map) {
          r.adopt(map.error());
          return;
        }
        e.time_map = *map;
      }
      return;
    default:
      return;  // read with another field (the target switch with the parts)
  }
}

// `plan_cap_n` is the plan's own force cap (its force_cap_n), which bounds the exercise's.
engine::Result<Exercise> exercise_from_json(const nlohmann::json& j, const std::string& path,
                                            const engine::RobotConfig& robot, double plan_cap_n) {
  JsonReader r(j, path);
  Exercise e;
  const std::string kind = r.one_of("kind", std::nullopt, enum_names(kExerciseKinds));
  const std::string mode =
      r.one_of("mode", std::string(engine::to_string(e.mode)), enum_names(kTherapyModes));
  if (!r.ok()) return *r.error();
  engine::exercise_kind_from_string(kind, e.kind);
  engine::therapy_mode_from_string(mode, e.mode);
  if (auto st = engine::check_kind_and_mode(e.kind, e.mode, r.field("mode"), !r.has("mode")); !st)
    return st.error();
  only_fields(r, e.kind, e.mode);

  // The settings first: the structured fields' rules and defaults use them (a part's duration).
  for (const PlanField& f : exercise_fields())
    if (is_scalar(f) && takes_field(f, e.kind, e.mode)) read_member(r, f, e);
  if (!r.ok()) return *r.error();
  std::optional<Eigen::Vector3d> new_target;
  for (const PlanField& f : exercise_fields()) {
    if (is_scalar(f) || f.type == PlanFieldType::choice || !takes_field(f, e.kind, e.mode))
      continue;
    read_structured(r, f, e, new_target);
    if (!r.ok()) return *r.error();
  }

  if (auto st = engine::check_exercise(e, plan_cap_n, robot, path); !st) return st.error();
  if (new_target) {
    if (auto st = engine::check_plan_point(robot, *new_target, r.field("new_target")); !st)
      return st.error();
  }
  return e;
}

nlohmann::json exercise_to_json(const Exercise& e) {
  nlohmann::json j = {{"kind", std::string(engine::to_string(e.kind))},
                      {"mode", std::string(engine::to_string(e.mode))}};
  const Eigen::Vector3d first = e.targets.empty() ? e.start : e.targets.front();
  for (const PlanField& f : exercise_fields()) {
    if (!f.written || !takes_field(f, e.kind, e.mode)) continue;
    const std::string name(f.name);
    write_member(j, f, e);
    if (member_as<FirstTarget>(f)) j[name] = point_to_json(first);
    if (f.type == PlanFieldType::points) {
      j[name] = nlohmann::json::array();
      for (const auto& t : e.targets) j[name].push_back(point_to_json(t));
    }
    if (f.type == PlanFieldType::parts) {
      j[name] = nlohmann::json::array();
      for (const auto& p : e.parts) j[name].push_back(object_to_json(part_fields(), p));
    }
    if (f.type == PlanFieldType::launch) j[name] = object_to_json(launch_fields(), e.launch);
    if (f.type == PlanFieldType::adaptation && e.adaptation.enabled) {
      j[name] = object_to_json(adaptation_fields(), e.adaptation);
      j[name]["kind"] = kAdaptationKind;
    }
    if (f.type == PlanFieldType::time_map) j[name] = time_map_to_json(e.time_map);
  }
  return j;
}

}  // namespace

engine::Result<engine::LoadedPlan> load_plan_json(const nlohmann::json& j, const std::string& path,
                                                  const engine::RobotConfig& robot) {
  JsonReader r(j, path);
  r.only(names_of(plan_fields()));
  engine::LoadedPlan loaded;
  engine::Plan& plan = loaded.plan;
  for (const PlanField& f : plan_fields()) read_member(r, f, plan);
  if (r.has("arm")) {
    plan.arm = r.one_of("arm", std::nullopt, {"left", "right"}) == "left" ? engine::PlanArm::left
                                                                          : engine::PlanArm::right;
  }
  const PlanField& list = plan_fields().back();
  const nlohmann::json& exercises =
      r.array(list.name, static_cast<std::size_t>(list.min), static_cast<std::size_t>(list.max));
  if (!r.ok()) return *r.error();
  for (std::size_t i = 0; i < exercises.size(); ++i) {
    auto e = exercise_from_json(exercises[i], index_field(r.field(list.name), i), robot,
                                plan.force_cap_n);
    if (!e) return e.error();
    plan.exercises.push_back(std::move(*e));
  }
  auto schedule = engine::check_plan_movements(plan, robot, r.field(list.name));
  if (!schedule) return schedule.error();
  loaded.schedule = std::move(*schedule);
  return loaded;
}

engine::Result<engine::Plan> plan_from_json(const nlohmann::json& j, const std::string& path,
                                            const engine::RobotConfig& robot) {
  auto loaded = load_plan_json(j, path, robot);
  if (!loaded) return loaded.error();
  return std::move(loaded->plan);
}

nlohmann::json plan_to_json(const engine::Plan& plan) {
  nlohmann::json j = object_to_json(plan_fields(), plan);
  if (plan.arm != engine::PlanArm::unspecified)
    j["arm"] = plan.arm == engine::PlanArm::left ? "left" : "right";
  nlohmann::json exercises = nlohmann::json::array();
  for (const Exercise& e : plan.exercises) exercises.push_back(exercise_to_json(e));
  j[std::string(plan_fields().back().name)] = std::move(exercises);
  return j;
}

nlohmann::json movement_to_json(const engine::Movement& m) {
  nlohmann::json offered = nlohmann::json::array();
  for (std::size_t i = 0; i < m.option_count(); ++i) offered.push_back(point_to_json(m.option(i)));
  nlohmann::json j = {{"index", m.index},
                      {"exercise", m.exercise_index},
                      {"kind", std::string(engine::to_string(m.kind))},
                      {"mode", std::string(engine::to_string(m.mode))},
                      {"from", point_to_json(m.path.start())},
                      {"to", point_to_json(m.path.end())},
                      {"targets", offered},
                      {"start_s", m.start_s},
                      {"duration_s", m.path.duration_s()},
                      {"rest_s", m.rest_s},
                      {"target_radius_m", m.target_radius_m},
                      {"is_return", m.is_return},
                      {"starts_where_previous_ended", m.starts_where_previous_ended}};
  if (m.has_ball) {
    j["launch"] = object_to_json(launch_fields(), m.ball);
    j["catch_radius_m"] = m.ball.catch_radius_m;
    j["ball_window_s"] = m.ball_window_s;
    j["intercept_s"] = m.intercept_s;
  }
  return j;
}

nlohmann::json demo_plan_json() {
  return nlohmann::json::parse(R"({"exercises": [{"kind": "point_to_point", "mode": "passive",
    "targets": [[0.12, 0, 0], [0, 0.1, 0.05]], "return_to_start": true, "duration_s": 1.5,
    "repetitions": 2}]})");
}

nlohmann::json demo_patient_model_json() {
  return {{"strength", 0}, {"seed", 7}};
}

}  // namespace bead::server
