#include "server/plan_json.hpp"

#include <gtest/gtest.h>

#include "server/json_reader.hpp"

namespace bead::server {
namespace {

using nlohmann::json;

engine::Error plan_error(const std::string& text) {
  auto r = plan_from_json(json::parse(text), "plan", engine::RobotConfig{});
  EXPECT_FALSE(r.ok()) << text;
  return r.ok() ? engine::Error{} : r.error();
}

TEST(PlanJson, DemoPlanReadsWithDefaults) {
  auto plan = plan_from_json(demo_plan_json(), "plan", engine::RobotConfig{});
  ASSERT_TRUE(plan.ok()) << plan.error().message;
  ASSERT_EQ(plan->exercises.size(), 1u);
  const auto& e = plan->exercises[0];
  EXPECT_EQ(e.targets.size(), 2u);
  EXPECT_TRUE(e.return_to_start);
  EXPECT_EQ(e.repetitions, 2);
  EXPECT_DOUBLE_EQ(e.duration_s, 1.5);
  EXPECT_DOUBLE_EQ(e.stiffness_n_per_m, 1000.0);
  EXPECT_DOUBLE_EQ(e.rest_s, 0.5);
}

TEST(PlanJson, RoundTripsThroughItsNormalForm) {
  auto plan = plan_from_json(demo_plan_json(), "plan", engine::RobotConfig{});
  ASSERT_TRUE(plan.ok());
  const json normal = plan_to_json(*plan);
  auto again = plan_from_json(normal, "plan", engine::RobotConfig{});
  ASSERT_TRUE(again.ok()) << again.error().message;
  EXPECT_EQ(plan_to_json(*again), normal);
}

TEST(PlanJson, ErrorsNameTheField) {
  EXPECT_EQ(plan_error(R"({})").field, "plan.exercises");
  EXPECT_EQ(plan_error(R"({"exercises": []})").field, "plan.exercises");
  EXPECT_EQ(plan_error(R"({"exercises": [{"kind": "juggle", "targets": [[0,0,0]]}]})").field,
            "plan.exercises[0].kind");
  const auto negative = plan_error(
      R"({"exercises": [{"kind": "point_to_point", "targets": [[0.1,0,0]], "duration_s": -1}]})");
  EXPECT_EQ(negative.field, "plan.exercises[0].duration_s");
  EXPECT_EQ(negative.code, "invalid_field");
  EXPECT_NE(negative.message.find("duration_s"), std::string::npos);
  EXPECT_EQ(
      plan_error(R"({"exercises": [{"kind": "point_to_point", "targets": [[0.1,0]]}]})").field,
      "plan.exercises[0].targets[0]");
  EXPECT_EQ(
      plan_error(R"({"exercises": [{"kind": "point_to_point", "targets": [[0,0,0]], "speed": 3}]})")
          .code,
      "unknown_field");
  EXPECT_EQ(
      plan_error(
          R"({"exercises": [{"kind": "point_to_point", "targets": [[0,0,0]], "repetitions": 1.5}]})")
          .field,
      "plan.exercises[0].repetitions");
}

TEST(PlanJson, PointsOutsideTheWorkspaceAreRefused) {
  // 0.5 m toward the patient is 0.96 m from the column: past the radial extension.
  const auto e = plan_error(
      R"({"exercises": [{"kind": "point_to_point", "targets": [[0.1,0,0], [-0.5,0,0]]}]})");
  EXPECT_EQ(e.field, "plan.exercises[0].targets[1]");
  EXPECT_NE(e.message.find("column"), std::string::npos) << e.message;
  EXPECT_EQ(
      plan_error(R"({"exercises": [{"kind": "point_to_point", "targets": [[0,0,0.3]]}]})").field,
      "plan.exercises[0].targets[0]");
}

}  // namespace
}  // namespace bead::server

namespace bead::server {
namespace {

TEST(JsonReader, StringLimitsCountCharactersNotBytes) {
  std::string name;
  for (int i = 0; i < 40; ++i) name += "\xE6\x9D\x8E";  // 40 CJK characters, 120 bytes
  const nlohmann::json body = {{"display_name", name}};
  JsonReader ok(body, "");
  EXPECT_EQ(ok.string("display_name", std::nullopt, 100, true), name);
  EXPECT_TRUE(ok.ok());
  JsonReader too_long(body, "");
  too_long.string("display_name", std::nullopt, 39, true);
  ASSERT_FALSE(too_long.ok());
  EXPECT_EQ(too_long.error()->field, "display_name");
}

}  // namespace
}  // namespace bead::server

namespace bead::server {
namespace {

TEST(PlanJson, ExerciseTimeMapIsReadCheckedAndWrittenBack) {
  auto plan = plan_from_json(json::parse(R"({"exercises": [{"kind": "point_to_point",
      "targets": [[0.1, 0, 0]], "duration_s": 2,
      "time_map": {"kind": "quadratic", "b_per_s": 1.5}}]})"),
                             "plan", engine::RobotConfig{});
  ASSERT_TRUE(plan.ok()) << plan.error().message;
  EXPECT_EQ(plan->exercises[0].time_map.kind, engine::TimeMapKind::quadratic);
  EXPECT_DOUBLE_EQ(plan->exercises[0].time_map.b_per_s, 1.5);
  EXPECT_EQ(plan_to_json(*plan)["exercises"][0]["time_map"],
            json::parse(R"({"kind": "quadratic", "b_per_s": 1.5})"));

  const auto too_steep = plan_error(R"({"exercises": [{"kind": "point_to_point",
      "targets": [[0.1, 0, 0]], "duration_s": 2, "time_map": {"kind": "quadratic", "b_per_s": 5}}]})");
  EXPECT_EQ(too_steep.field, "plan.exercises[0].time_map.b_per_s");
  EXPECT_NE(too_steep.message.find("outside [0, 2]"), std::string::npos) << too_steep.message;

  const auto progress = plan_error(R"({"exercises": [{"kind": "point_to_point",
      "targets": [[0.1, 0, 0]], "time_map": {"kind": "progress"}}]})");
  EXPECT_EQ(progress.field, "plan.exercises[0].time_map.kind");
  EXPECT_NE(progress.message.find("active"), std::string::npos) << progress.message;

  const auto unknown = plan_error(R"({"exercises": [{"kind": "point_to_point",
      "targets": [[0.1, 0, 0]], "time_map": {"kind": "linear", "b_per_s": 1}}]})");
  EXPECT_EQ(unknown.field, "plan.exercises[0].time_map.b_per_s");
}

}  // namespace
}  // namespace bead::server
