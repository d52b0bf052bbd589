// The OpenAPI description the server serves (docs/openapi.json built in, the plan schema put
// in): the plan is the plan schema's, every reference resolves, and the error codes and the
// enums are the server's own.
#include "server/json/openapi_document.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <optional>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "engine/core/error_code.hpp"
#include "engine/therapy/plan.hpp"
#include "engine/therapy/sample.hpp"
#include "engine/therapy/session_state.hpp"
#include "server/http/error_reply.hpp"
#include "server/json/plan_schema.hpp"

namespace bead::server {
namespace {

using json = nlohmann::ordered_json;
using engine::ErrorCode;

const json& doc() {
  return openapi_document();
}

const json& schemas() {
  return doc().at("components").at("schemas");
}

std::set<std::string> strings(const json& array) {
  std::set<std::string> out;
  for (const auto& v : array) out.insert(v.get<std::string>());
  return out;
}

void collect_refs(const json& node, std::vector<std::string>& out) {
  if (node.is_array()) {
    for (const auto& item : node) collect_refs(item, out);
  } else if (node.is_object()) {
    for (const auto& [key, value] : node.items()) {
      if (key == "$ref" && value.is_string())
        out.push_back(value.get<std::string>());
      else
        collect_refs(value, out);
    }
  }
}

// Every value of the enum, from its first to its last (error_code.cpp's table is in this order).
std::vector<ErrorCode> every_error_code() {
  std::vector<ErrorCode> codes;
  for (int i = 0; i <= static_cast<int>(ErrorCode::telemetry_gap); ++i)
    codes.push_back(static_cast<ErrorCode>(i));
  return codes;
}

TEST(OpenApiDocument, IsOpenApi31WithTheSourceFilesPaths) {
  EXPECT_EQ(doc().at("openapi").get<std::string>().substr(0, 4), "3.1.");
  const json source = json::parse(openapi_source_text());
  EXPECT_EQ(doc().at("paths"), source.at("paths"));
  EXPECT_EQ(doc().at("info"), source.at("info"));
  EXPECT_EQ(json::parse(openapi_document_text()), doc());
}

TEST(OpenApiDocument, ThePlanIsThePlanSchemaPutInForThePlaceholder) {
  const json source = json::parse(openapi_source_text());
  // docs/openapi.json holds a placeholder, never a copy of the schema.
  const json& placeholder = source.at("components").at("schemas").at("Plan");
  EXPECT_EQ(placeholder.value("x-bead-replaced-by", ""), "GET /api/schema/plan");
  EXPECT_FALSE(placeholder.contains("$defs"));

  const json& plan = schemas().at("Plan");
  EXPECT_EQ(plan, plan_schema_for_openapi());
  EXPECT_FALSE(plan.contains("$id"));
  EXPECT_FALSE(plan.contains("$schema"));
  // The same schema as GET /api/schema/plan but for the references, which point into the
  // description.
  json same = plan_json_schema();
  same.erase("$id");
  same.erase("$schema");
  std::string text = same.dump();
  for (std::size_t at = 0; (at = text.find("\"#/$defs/", at)) != std::string::npos;) {
    text.replace(at, 9, "\"#/components/schemas/Plan/$defs/");
    at += 9;
  }
  EXPECT_EQ(json::parse(text), plan);
}

TEST(OpenApiDocument, EveryReferenceResolvesInTheDocument) {
  std::vector<std::string> refs;
  collect_refs(doc(), refs);
  ASSERT_GT(refs.size(), 100u);
  for (const std::string& ref : refs) {
    ASSERT_EQ(ref.substr(0, 2), "#/") << "an external reference: " << ref;
    EXPECT_TRUE(doc().contains(json::json_pointer(ref.substr(1)))) << ref << " does not resolve";
  }
}

// components.schemas.ErrorCode lists the codes a client can receive: those whose status is not
// 500, and internal_error, which every other fault reaches a client as
// (server/http/internal_error.cpp); Error<status> the codes of each status.
TEST(OpenApiDocument, TheErrorCodesAreTheServersByStatus) {
  std::set<std::string> visible;
  std::map<int, std::set<std::string>> by_status;
  for (ErrorCode code : every_error_code()) {
    const int status = static_cast<int>(status_for(engine::Error{code, "", ""}));
    if (status == 500 && code != ErrorCode::internal_error) continue;
    visible.insert(std::string(to_string(code)));
    by_status[status].insert(std::string(to_string(code)));
  }
  EXPECT_EQ(strings(schemas().at("ErrorCode").at("enum")), visible);

  std::map<int, std::set<std::string>> described;
  const std::regex name("Error([0-9]{3})");
  for (const auto& [key, schema] : schemas().items()) {
    std::smatch m;
    if (!std::regex_match(key, m, name)) continue;
    const json& codes =
        schema.at("allOf").at(1).at("properties").at("error").at("properties").at("code");
    described[std::stoi(m[1])] = strings(codes.at("enum"));
  }
  EXPECT_EQ(described, by_status);
}

// every_error_code() is the whole table of engine/core/error_code.cpp.
TEST(OpenApiDocument, TheCodesReadAreTheWholeErrorCodeTable) {
  std::ifstream file(std::string(BEAD_FIXTURES) + "/../../engine/core/error_code.cpp");
  ASSERT_TRUE(file) << "cannot read engine/core/error_code.cpp";
  std::stringstream text;
  text << file.rdbuf();
  const std::string source = text.str();
  std::vector<std::string> table;
  const std::regex row("\\{ErrorCode::(\\w+), \"(\\w+)\"\\}");
  for (auto it = std::sregex_iterator(source.begin(), source.end(), row);
       it != std::sregex_iterator(); ++it)
    table.push_back((*it)[2]);
  std::vector<std::string> read;
  for (ErrorCode code : every_error_code()) read.emplace_back(to_string(code));
  EXPECT_EQ(read, table) << "a code was added after telemetry_gap: make every_error_code() end "
                            "at the enum's last value";
}

std::vector<std::string> enum_of(const std::string& schema) {
  std::vector<std::string> out;
  for (const auto& v : schemas().at(schema).at("enum")) out.push_back(v.get<std::string>());
  return out;
}

// The description's enums name the engine's values, in the engine's order (a value the engine
// lacks does not parse).
template <class Enum, class Parse>
void expect_engine_enum(const std::string& schema, Parse parse) {
  const auto names = enum_of(schema);
  ASSERT_FALSE(names.empty()) << schema;
  for (std::size_t i = 0; i < names.size(); ++i) {
    const std::optional<Enum> value = parse(names[i]);
    ASSERT_TRUE(value) << schema << ": the engine has no value " << names[i];
    EXPECT_EQ(static_cast<std::size_t>(*value), i) << schema << ": " << names[i] << " out of order";
  }
}

TEST(OpenApiDocument, TheEnumsAreTheEnginesNames) {
  expect_engine_enum<engine::SessionState>("SessionState", engine::session_state_from_string);
  expect_engine_enum<engine::SessionCommand>("Command", engine::session_command_from_string);
  expect_engine_enum<engine::SessionEventKind>("EventKind", engine::session_event_kind_from_string);
  expect_engine_enum<engine::ExerciseKind>(
      "ExerciseKind", [](std::string_view text) -> std::optional<engine::ExerciseKind> {
        engine::ExerciseKind kind{};
        if (!engine::exercise_kind_from_string(text, kind)) return std::nullopt;
        return kind;
      });
  expect_engine_enum<engine::TherapyMode>(
      "TherapyMode", [](std::string_view text) -> std::optional<engine::TherapyMode> {
        engine::TherapyMode mode{};
        if (!engine::therapy_mode_from_string(text, mode)) return std::nullopt;
        return mode;
      });
  expect_engine_enum<engine::TrialOutcome>(
      "TrialOutcome", [](std::string_view text) -> std::optional<engine::TrialOutcome> {
        engine::TrialOutcome outcome{};
        if (!engine::trial_outcome_from_string(text, outcome)) return std::nullopt;
        return outcome;
      });
}

}  // namespace
}  // namespace bead::server
