// The plan's one field table: its JSON Schema, the reader and the writer agree on every field of
// every exercise kind and mode, and the defaults are the engine structs'.
#include "server/json/plan_schema.hpp"

#include <gtest/gtest.h>

#include <set>
#include <string>

#include "server/json/plan_json.hpp"

namespace bead::server {
namespace {

// In the schema's order, which is the table's.
using json = nlohmann::ordered_json;

const json& schema() {
  return plan_json_schema();
}

engine::Result<engine::Plan> read_exercise(const json& exercise) {
  return plan_from_json({{"exercises", {nlohmann::json(exercise)}}}, "plan", engine::RobotConfig{});
}

const json& definition(const json& property) {
  const std::string ref = property.at("$ref").get<std::string>();
  return schema().at("$defs").at(ref.substr(std::string("#/$defs/").size()));
}

// The variants of the exercise schema: one per kind and mode a plan may have.
std::vector<json> variants() {
  const json& list = schema().at("$defs").at("exercise").at("oneOf");
  return {list.begin(), list.end()};
}

// An exercise with only the variant's required fields, from the schema's examples.
json minimal_exercise(const json& variant) {
  json e = json::object();
  for (const auto& [key, property] : variant.at("properties").items()) {
    if (property.contains("const")) e[key] = property.at("const");
  }
  for (const auto& name : variant.at("required")) {
    const std::string key = name.get<std::string>();
    if (e.contains(key)) continue;
    const json& def = definition(variant.at("properties").at(key));
    EXPECT_TRUE(def.contains("examples")) << key << " is required but has no example";
    if (def.contains("examples")) e[key] = def.at("examples")[0];
  }
  if (e.at("kind") == "superposition")
    e["parts"] = definition(variant["properties"]["parts"])["examples"][0];
  return e;
}

TEST(PlanSchema, IsADraft2020SchemaWithAVariantPerKindAndMode) {
  EXPECT_EQ(schema().at("$schema"), "https://json-schema.org/draft/2020-12/schema");
  const auto all = variants();
  EXPECT_EQ(all.size(), 14u) << "5 kinds × 3 modes, without a passive fork";
  std::set<std::string> seen;
  for (const json& v : all) {
    seen.insert(v["properties"]["kind"]["const"].get<std::string>() + "/" +
                v["properties"]["mode"]["const"].get<std::string>());
    EXPECT_FALSE(v.at("additionalProperties").get<bool>());
  }
  EXPECT_FALSE(seen.contains("fork/passive"));
  EXPECT_TRUE(seen.contains("intercept/active"));
}

TEST(PlanSchema, EveryFieldHasALabelAndHelp) {
  std::size_t fields = 0;
  for (const auto& [name, def] : schema().at("$defs").items()) {
    if (!def.contains("x-group")) continue;
    ++fields;
    EXPECT_FALSE(def.value("title", "").empty()) << name;
    EXPECT_GT(def.value("description", "").size(), 10u) << name;
  }
  EXPECT_EQ(fields, exercise_fields().size() - 2) << "every exercise field but kind and mode";
  EXPECT_EQ(schema()["properties"]["force_cap_n"]["default"], 100.0);
}

TEST(PlanSchema, TheDefaultsAreTheEngineStructs) {
  const engine::Exercise e;
  const json& defs = schema().at("$defs");
  EXPECT_EQ(defs["duration_s"]["default"], e.duration_s);
  EXPECT_EQ(defs["rest_s"]["default"], e.rest_s);
  EXPECT_EQ(defs["repetitions"]["default"], e.repetitions);
  EXPECT_EQ(defs["stiffness_n_per_m"]["default"], e.stiffness_n_per_m);
  EXPECT_EQ(defs["force_threshold_n"]["default"], e.force_threshold_n);
  EXPECT_EQ(defs["movement_timeout_s"]["default"], e.movement_timeout_s);
  EXPECT_EQ(defs["start"]["default"], json::parse("[0, 0, 0]"));
  // A part lasts as long as the exercise's movements unless it says otherwise.
  EXPECT_FALSE(defs["part"]["properties"]["duration_s"].contains("default"));
  EXPECT_EQ(defs["part"]["properties"]["duration_s"]["x-default-field"], "duration_s");
  EXPECT_FALSE(defs["height_m"].contains("default")) << "a required field has no default";
}

// Reading and writing go by the same table: a minimal exercise reads, and writes back every
// field of its variant (but the target switch, written as its part) with the schema's default.
TEST(PlanSchema, ReaderWriterAndSchemaAgreeOnEveryVariant) {
  for (const json& v : variants()) {
    const json exercise = minimal_exercise(v);
    SCOPED_TRACE(exercise.dump());
    auto plan = read_exercise(exercise);
    ASSERT_TRUE(plan.ok()) << plan.error().message;
    const json written = json(plan_to_json(*plan)["exercises"][0]);
    std::set<std::string> expected, got;
    for (const auto& [key, property] : v.at("properties").items()) {
      if (key == "switch_at_s" || key == "new_target") continue;
      if (key == "adaptation") continue;  // a rule the exercise may have: written when it has
      expected.insert(key);
      if (exercise.contains(key) || !written.contains(key)) continue;
      const json fallback = property.contains("default")
                                ? property.at("default")
                                : definition(property).value("default", json());
      if (!fallback.is_null()) {
        EXPECT_EQ(written.at(key), fallback) << key;
      }
    }
    for (const auto& [key, value] : written.items()) got.insert(key);
    EXPECT_EQ(got, expected);
  }
}

TEST(PlanSchema, AnAdaptationRuleIsReadWithItsDefaultsAndWrittenBack) {
  const json exercise = json::parse(R"({"kind": "point_to_point", "mode": "active_assisted",
    "targets": [[0.12, 0, 0]], "adaptation": {"kind": "assist_as_needed", "step": 0.2}})");
  auto plan = read_exercise(exercise);
  ASSERT_TRUE(plan.ok()) << plan.error().message;
  const auto& rule = plan->exercises[0].adaptation;
  EXPECT_TRUE(rule.enabled);
  EXPECT_EQ(rule.step, 0.2);
  EXPECT_EQ(rule.successes_to_lower, engine::AssistAsNeeded{}.successes_to_lower);
  const json written = json(plan_to_json(*plan)["exercises"][0]);
  EXPECT_EQ(written.at("adaptation").at("kind"), "assist_as_needed");
  EXPECT_EQ(written.at("adaptation").at("step"), 0.2);
  // Bounds the wrong way round, another kind, a passive exercise: refused, naming the field.
  json crossed = exercise;
  crossed["adaptation"]["min_assistance"] = 0.8;
  crossed["adaptation"]["max_assistance"] = 0.5;
  EXPECT_EQ(read_exercise(crossed).error().field, "plan.exercises[0].adaptation.max_assistance");
  json other = exercise;
  other["adaptation"]["kind"] = "staircase";
  EXPECT_EQ(read_exercise(other).error().field, "plan.exercises[0].adaptation.kind");
  json passive = exercise;
  passive["mode"] = "passive";
  const auto refused = read_exercise(passive);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.error().code, "unknown_field");
  EXPECT_NE(refused.error().message.find("active_assisted"), std::string::npos)
      << refused.error().message;
}

TEST(PlanSchema, AnUnknownFieldListsTheVariantsFields) {
  for (const json& v : variants()) {
    json exercise = minimal_exercise(v);
    exercise["speed"] = 2;
    auto plan = read_exercise(exercise);
    ASSERT_FALSE(plan.ok());
    EXPECT_EQ(plan.error().code, "unknown_field");
    EXPECT_EQ(plan.error().field, "plan.exercises[0].speed");
    std::string list;
    for (const auto& [key, property] : v.at("properties").items())
      list += (list.empty() ? "" : ", ") + key;
    EXPECT_NE(plan.error().message.find("(known: " + list + ")"), std::string::npos)
        << plan.error().message << "\nexpected the list " << list;
  }
}

}  // namespace
}  // namespace bead::server
