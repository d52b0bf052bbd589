// plan_json_schema(): the field tables of plan_schema.cpp as a JSON Schema (draft 2020-12).
#include <string>

#include "engine/core/enum_names.hpp"
#include "server/json/plan_frame.hpp"
#include "server/json/plan_schema.hpp"

namespace bead::server {
namespace {

using engine::ExerciseKind;
using engine::TherapyMode;
using engine::TimeMapKind;
using OrderedJson = nlohmann::ordered_json;

constexpr TimeMapKind kTimeMapKinds[] = {TimeMapKind::linear, TimeMapKind::quadratic,
                                         TimeMapKind::progress};

constexpr engine::EnumNames<PlanFieldGroup, 5> kGroups{
    {"exercise", "where", "timing", "mode", "guidance"}};

// The name of the field's definition: its name, or with its kind when two kinds' fields share
// the name (a point-to-point's targets and a fork's).
std::string definition_name(const PlanField& field) {
  int same = 0;
  for (const PlanField& f : exercise_fields()) same += f.name == field.name ? 1 : 0;
  if (same < 2) return std::string(field.name);
  for (ExerciseKind kind : kExerciseKinds) {
    if (field.kinds & kind_bit(kind))
      return std::string(field.name) + "_" + std::string(engine::to_string(kind));
  }
  return std::string(field.name);
}

std::string def_ref(const std::string& definition) {
  return "#/$defs/" + definition;
}

// An array of min..max entries of the shape `item`.
OrderedJson array_schema(const std::string& item, const PlanField& field) {
  return {{"type", "array"},
          {"items", {{"$ref", def_ref(item)}}},
          {"minItems", static_cast<std::size_t>(field.min)},
          {"maxItems", static_cast<std::size_t>(field.max)}};
}

OrderedJson value_schema(const PlanField& field) {
  switch (field.type) {
    case PlanFieldType::number:
      return {{"type", "number"}, {"minimum", field.min}, {"maximum", field.max}};
    case PlanFieldType::integer:
      return {{"type", "integer"},
              {"minimum", static_cast<long long>(field.min)},
              {"maximum", static_cast<long long>(field.max)}};
    case PlanFieldType::boolean:
      return {{"type", "boolean"}};
    case PlanFieldType::point:
      return {{"$ref", def_ref(field.position ? "position" : "point")}};
    case PlanFieldType::points:
      return array_schema(field.position ? "position" : "point", field);
    case PlanFieldType::time_map:
      return {{"$ref", def_ref("time_map_spec")}};
    case PlanFieldType::parts:
      return array_schema("part", field);
    case PlanFieldType::launch:
      return {{"$ref", def_ref("launch_spec")}};
    case PlanFieldType::adaptation:
      return {{"$ref", def_ref("adaptation_spec")}};
    case PlanFieldType::exercises:
      return array_schema("exercise", field);
    case PlanFieldType::choice:
      break;
  }
  return OrderedJson::object();
}

// A field's schema with its annotations: label, help, unit, group, step, default, example.
OrderedJson field_schema(const PlanField& field, TherapyMode mode = TherapyMode::passive) {
  OrderedJson j = value_schema(field);
  j["title"] = field.label;
  j["description"] = field.help;
  if (!field.unit.empty()) j["x-unit"] = field.unit;
  if (field.group != PlanFieldGroup::exercise) j["x-group"] = kGroups.name(field.group);
  if (field.advanced) j["x-advanced"] = true;
  if (field.step > 0.0) j["x-step"] = field.step;
  if (const auto d = field_default(field, mode); !d.is_null()) j["default"] = OrderedJson(d);
  if (!field.default_field.empty()) j["x-default-field"] = field.default_field;
  if (!field.example.empty())
    j["examples"] = OrderedJson::array({OrderedJson::parse(field.example)});
  return j;
}

OrderedJson object_schema(const std::vector<PlanField>& fields) {
  OrderedJson properties = OrderedJson::object();
  OrderedJson required = OrderedJson::array();
  for (const PlanField& f : fields) {
    properties[std::string(f.name)] = field_schema(f);
    if (f.required) required.push_back(f.name);
  }
  return {{"type", "object"},
          {"properties", std::move(properties)},
          {"required", std::move(required)},
          {"additionalProperties", false}};
}

OrderedJson choices_schema(const std::vector<std::pair<std::string_view, PlanChoice>>& choices) {
  OrderedJson one_of = OrderedJson::array();
  for (const auto& [name, choice] : choices)
    one_of.push_back({{"const", name}, {"title", choice.label}, {"description", choice.help}});
  return {{"type", "string"}, {"oneOf", std::move(one_of)}};
}

OrderedJson reach_point_schema() {
  OrderedJson names = OrderedJson::array();
  for (std::string_view name : kReachDirectionNames) names.push_back(name);
  return {{"type", "object"},
          {"properties",
           {{"reach_percent",
             {{"type", "number"},
              {"minimum", 0},
              {"maximum", kMaxReachPercent},
              {"title", "Share of reach"},
              {"x-unit", "%"},
              {"description",
               "How far along the direction, in percent of the patient's reach "
               "from the centre of their workspace (100: as far as they reach)"}}},
            {"direction",
             {{"title", "Direction"},
              {"description",
               "In the patient's frame: one or more of the names joined by '-' "
               "(\"forward-right\"), or [x, y, z]"},
              {"oneOf", OrderedJson::array({{{"type", "string"}, {"x-names", names}},
                                            {{"$ref", def_ref("point")}}})}}}}},
          {"required", OrderedJson::array({"reach_percent"})},
          {"additionalProperties", false}};
}

OrderedJson time_map_schema() {
  OrderedJson kinds = OrderedJson::array();
  for (TimeMapKind k : kTimeMapKinds) kinds.push_back(engine::to_string(k));
  return {{"type", "object"},
          {"properties",
           {{"kind", {{"enum", kinds}, {"default", "linear"}}},
            {"b_per_s",
             {{"type", "number"},
              {"minimum", 0},
              {"title", "Speed-up"},
              {"x-unit", "1/s"},
              {"description",
               "quadratic only: how fast the movement speeds up (0 to 4 / duration_s); with "
               "0 it runs evenly"}}}}},
          {"required", OrderedJson::array({"kind"})},
          {"additionalProperties", false}};
}

// The exercise of one kind and mode: its fields, what it requires, nothing else.
OrderedJson variant_schema(ExerciseKind kind, TherapyMode mode) {
  OrderedJson properties = OrderedJson::object();
  OrderedJson required = OrderedJson::array({"kind"});
  if (mode != TherapyMode::passive) required.push_back("mode");
  for (const PlanField& f : exercise_fields()) {
    if (!takes_field(f, kind, mode)) continue;
    const std::string name(f.name);
    if (name == "kind") {
      properties[name] = {{"const", engine::to_string(kind)}};
    } else if (name == "mode") {
      properties[name] = {{"const", engine::to_string(mode)}};
    } else if (f.type == PlanFieldType::time_map) {
      OrderedJson allowed = OrderedJson::array();
      for (TimeMapKind k : kTimeMapKinds)
        if (engine::mode_allows_time_map(mode, k)) allowed.push_back(engine::to_string(k));
      properties[name] = {{"$ref", def_ref(definition_name(f))},
                          {"default", OrderedJson(field_default(f, mode))},
                          {"properties", {{"kind", {{"enum", std::move(allowed)}}}}}};
    } else {
      properties[name] = {{"$ref", def_ref(definition_name(f))}};
    }
    if (f.required && name != "kind") required.push_back(name);
  }
  OrderedJson j = {{"title", std::string(kind_choice(kind).label) + " (" +
                                 std::string(mode_choice(mode).label) + ")"},
                   {"type", "object"},
                   {"properties", std::move(properties)},
                   {"required", std::move(required)},
                   {"additionalProperties", false}};
  if (kind == ExerciseKind::superposition) {
    // Later movements, or a target switch: one of the two.
    j["oneOf"] = OrderedJson::array(
        {{{"required", OrderedJson::array({"parts"})},
          {"not",
           {{"anyOf", OrderedJson::array({{{"required", OrderedJson::array({"switch_at_s"})}},
                                          {{"required", OrderedJson::array({"new_target"})}}})}}}},
         {{"required", OrderedJson::array({"switch_at_s", "new_target"})},
          {"not", {{"required", OrderedJson::array({"parts"})}}}}});
  }
  return j;
}

OrderedJson build_schema() {
  OrderedJson defs = OrderedJson::object();
  defs["point"] = {{"type", "array"},
                   {"items", {{"type", "number"}}},
                   {"minItems", 3},
                   {"maxItems", 3},
                   {"description",
                    "[x, y, z] in metres from the centre of the workspace: x toward the robot, "
                    "y to the patient's right, z up"}};
  defs["reach_point"] = reach_point_schema();
  defs["position"] = {
      {"description",
       "A place the hand goes: a point in metres, or a share of the patient's calibrated reach "
       "along a direction (resolved when a session is created)"},
      {"oneOf",
       OrderedJson::array({{{"$ref", def_ref("point")}}, {{"$ref", def_ref("reach_point")}}})}};
  // The shapes fields share; each field's own definition is under its name.
  defs["time_map_spec"] = time_map_schema();
  defs["part"] = object_schema(part_fields());
  defs["launch_spec"] = object_schema(launch_fields());
  OrderedJson adaptation = object_schema(adaptation_fields());
  adaptation["properties"]["kind"] = {{"const", kAdaptationKind}};
  adaptation["required"].push_back("kind");
  defs["adaptation_spec"] = std::move(adaptation);
  std::vector<std::pair<std::string_view, PlanChoice>> kinds, modes;
  for (ExerciseKind k : kExerciseKinds) kinds.emplace_back(engine::to_string(k), kind_choice(k));
  for (TherapyMode m : kTherapyModes) modes.emplace_back(engine::to_string(m), mode_choice(m));
  for (const PlanField& f : exercise_fields()) {
    OrderedJson schema = f.name == "kind"   ? choices_schema(kinds)
                         : f.name == "mode" ? choices_schema(modes)
                                            : OrderedJson::object();
    const OrderedJson annotated = field_schema(f);
    for (const auto& [key, value] : annotated.items()) schema[key] = value;
    defs[definition_name(f)] = std::move(schema);
  }
  OrderedJson variants = OrderedJson::array();
  for (ExerciseKind k : kExerciseKinds) {
    for (TherapyMode m : kTherapyModes)
      if (engine::kind_takes_mode(k, m)) variants.push_back(variant_schema(k, m));
  }
  defs["exercise"] = {{"type", "object"},
                      {"required", OrderedJson::array({"kind"})},
                      {"oneOf", std::move(variants)}};

  OrderedJson root = {
      {"$schema", "https://json-schema.org/draft/2020-12/schema"},
      {"$id", "/api/schema/plan"},
      {"title", "Bead session plan"},
      {"description",
       "A therapy session's plan (docs/api.md \"Plans\"). Beyond these fields the "
       "server checks every point and planned path against the robot's workspace."}};
  OrderedJson plan = object_schema(plan_fields());
  plan["properties"]["arm"]["enum"] = OrderedJson::array({"left", "right"});
  for (const auto& [key, value] : plan.items()) root[key] = value;
  root["$defs"] = std::move(defs);
  return root;
}

}  // namespace

const nlohmann::ordered_json& plan_json_schema() {
  static const OrderedJson schema = build_schema();
  return schema;
}

}  // namespace bead::server
