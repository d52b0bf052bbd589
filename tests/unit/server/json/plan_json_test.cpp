#include "server/json/plan_json.hpp"

#include <gtest/gtest.h>

#include "server/json/json_reader.hpp"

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

namespace bead::server {
namespace {

using engine::ExerciseKind;
using engine::TherapyMode;
using engine::TimeMapKind;

engine::Exercise one_exercise(const std::string& exercise) {
  const std::string text = R"({"exercises": [)" + exercise + "]}";
  auto r = plan_from_json(json::parse(text), "plan", engine::RobotConfig{});
  EXPECT_TRUE(r.ok()) << text << "\n" << (r.ok() ? "" : r.error().message);
  return r.ok() && !r->exercises.empty() ? r->exercises[0] : engine::Exercise{};
}

engine::Error exercise_error(const std::string& exercise) {
  return plan_error(R"({"exercises": [)" + exercise + "]}");
}

bool mentions(const engine::Error& e, const std::string& phrase) {
  return e.message.find(phrase) != std::string::npos;
}

void expect_same(const engine::Exercise& a, const engine::Exercise& b) {
  EXPECT_EQ(a.kind, b.kind);
  EXPECT_EQ(a.mode, b.mode);
  EXPECT_EQ(a.start, b.start);
  EXPECT_EQ(a.targets, b.targets);
  EXPECT_EQ(a.return_to_start, b.return_to_start);
  EXPECT_EQ(a.duration_s, b.duration_s);
  EXPECT_EQ(a.time_map.kind, b.time_map.kind);
  EXPECT_EQ(a.time_map.b_per_s, b.time_map.b_per_s);
  EXPECT_EQ(a.repetitions, b.repetitions);
  EXPECT_EQ(a.rest_s, b.rest_s);
  EXPECT_EQ(a.stiffness_n_per_m, b.stiffness_n_per_m);
  EXPECT_EQ(a.damping_ns_per_m, b.damping_ns_per_m);
  EXPECT_EQ(a.assistance, b.assistance);
  EXPECT_EQ(a.force_cap_n, b.force_cap_n);
  EXPECT_EQ(a.height_m, b.height_m);
  ASSERT_EQ(a.parts.size(), b.parts.size());
  for (std::size_t i = 0; i < a.parts.size(); ++i) {
    EXPECT_EQ(a.parts[i].displacement, b.parts[i].displacement);
    EXPECT_EQ(a.parts[i].start_s, b.parts[i].start_s);
    EXPECT_EQ(a.parts[i].duration_s, b.parts[i].duration_s);
  }
  EXPECT_EQ(a.launch.position, b.launch.position);
  EXPECT_EQ(a.launch.velocity, b.launch.velocity);
  EXPECT_EQ(a.launch.gravity, b.launch.gravity);
  EXPECT_EQ(a.launch.catch_radius_m, b.launch.catch_radius_m);
  EXPECT_EQ(a.force_threshold_n, b.force_threshold_n);
  EXPECT_EQ(a.initiation_timeout_s, b.initiation_timeout_s);
  EXPECT_EQ(a.corridor_m, b.corridor_m);
  EXPECT_EQ(a.stall_s, b.stall_s);
  EXPECT_EQ(a.movement_timeout_s, b.movement_timeout_s);
  EXPECT_EQ(a.target_radius_m, b.target_radius_m);
}

// A ball thrown from 1 m in front of the patient's side of the workspace, up and over the
// centre: it is inside the workspace from about 0.48 s to 0.58 s after its launch.
constexpr const char* kLaunch = R"("launch": {"position": [-1, 0, 0.1], "velocity": [2, 0, 2.5]})";

TEST(PlanJson, ModeDefaults) {
  const auto passive = one_exercise(R"({"kind": "point_to_point", "targets": [[0.1, 0, 0]]})");
  EXPECT_EQ(passive.mode, TherapyMode::passive);
  EXPECT_EQ(passive.time_map.kind, TimeMapKind::linear);
  EXPECT_DOUBLE_EQ(passive.target_radius_m, 0.02);

  const auto assisted = one_exercise(
      R"({"kind": "point_to_point", "mode": "active_assisted", "targets": [[0.1, 0, 0]]})");
  EXPECT_EQ(assisted.mode, TherapyMode::active_assisted);
  EXPECT_EQ(assisted.time_map.kind, TimeMapKind::linear);
  EXPECT_DOUBLE_EQ(assisted.force_threshold_n, 3.0);
  EXPECT_DOUBLE_EQ(assisted.initiation_timeout_s, 10.0);

  const auto active =
      one_exercise(R"({"kind": "point_to_point", "mode": "active", "targets": [[0.1, 0, 0]]})");
  EXPECT_EQ(active.mode, TherapyMode::active);
  EXPECT_EQ(active.time_map.kind, TimeMapKind::progress);
  EXPECT_DOUBLE_EQ(active.corridor_m, 0.02);
  EXPECT_DOUBLE_EQ(active.stall_s, 3.0);
  EXPECT_DOUBLE_EQ(active.movement_timeout_s, 120.0);

  const auto set = one_exercise(R"({"kind": "point_to_point", "mode": "active",
      "targets": [[0.1, 0, 0]], "corridor_m": 0.05, "stall_s": 1.5, "movement_timeout_s": 30,
      "target_radius_m": 0.01})");
  EXPECT_DOUBLE_EQ(set.corridor_m, 0.05);
  EXPECT_DOUBLE_EQ(set.stall_s, 1.5);
  EXPECT_DOUBLE_EQ(set.movement_timeout_s, 30.0);
  EXPECT_DOUBLE_EQ(set.target_radius_m, 0.01);
}

TEST(PlanJson, FieldsOfAnotherKindOrModeAreUnknown) {
  const auto corridor =
      exercise_error(R"({"kind": "point_to_point", "targets": [[0.1, 0, 0]], "corridor_m": 0.02})");
  EXPECT_EQ(corridor.code, "unknown_field");
  EXPECT_EQ(corridor.field, "plan.exercises[0].corridor_m");
  EXPECT_TRUE(mentions(corridor, "a passive point_to_point exercise")) << corridor.message;
  EXPECT_TRUE(mentions(corridor, "for mode \"active\"")) << corridor.message;

  const auto threshold = exercise_error(R"({"kind": "point_to_point", "mode": "active",
      "targets": [[0.1, 0, 0]], "force_threshold_n": 5})");
  EXPECT_EQ(threshold.code, "unknown_field");
  EXPECT_EQ(threshold.field, "plan.exercises[0].force_threshold_n");

  EXPECT_EQ(exercise_error(R"({"kind": "point_to_point", "mode": "active_assisted",
      "targets": [[0.1, 0, 0]], "stall_s": 2})")
                .field,
            "plan.exercises[0].stall_s");
  // An intercept lasts the ball's flight: it has no movement timeout.
  const auto intercept = exercise_error(R"({"kind": "intercept", "mode": "active", )" +
                                        std::string(kLaunch) + R"(, "movement_timeout_s": 5})");
  EXPECT_EQ(intercept.code, "unknown_field");
  EXPECT_EQ(intercept.field, "plan.exercises[0].movement_timeout_s");
  EXPECT_TRUE(mentions(intercept, "ball's flight")) << intercept.message;

  EXPECT_EQ(exercise_error(R"({"kind": "up_and_over", "to": [0.1, 0, 0], "height_m": 0.05,
      "targets": [[0.1, 0, 0]]})")
                .field,
            "plan.exercises[0].targets");
  EXPECT_EQ(exercise_error(R"({"kind": "intercept", )" + std::string(kLaunch) +
                           R"(, "targets": [[0.1, 0, 0]]})")
                .field,
            "plan.exercises[0].targets");
  EXPECT_EQ(exercise_error(R"({"kind": "point_to_point", "targets": [[0.1, 0, 0]],
      "height_m": 0.1})")
                .code,
            "unknown_field");
  EXPECT_EQ(exercise_error(R"({"kind": "point_to_point", "mode": "resistive",
      "targets": [[0.1, 0, 0]]})")
                .field,
            "plan.exercises[0].mode");
}

TEST(PlanJson, ModeFieldsAreChecked) {
  const auto above_cap = exercise_error(R"({"kind": "point_to_point", "mode": "active_assisted",
      "targets": [[0.1, 0, 0]], "force_cap_n": 20, "force_threshold_n": 25})");
  EXPECT_EQ(above_cap.field, "plan.exercises[0].force_threshold_n");
  EXPECT_TRUE(mentions(above_cap, "above the force cap")) << above_cap.message;
  // The default threshold (3 N) against a lower cap.
  EXPECT_EQ(exercise_error(R"({"kind": "point_to_point", "mode": "active_assisted",
      "targets": [[0.1, 0, 0]], "force_cap_n": 2})")
                .field,
            "plan.exercises[0].force_threshold_n");
  EXPECT_EQ(exercise_error(R"({"kind": "point_to_point", "mode": "active_assisted",
      "targets": [[0.1, 0, 0]], "force_threshold_n": 60})")
                .field,
            "plan.exercises[0].force_threshold_n");
  EXPECT_EQ(exercise_error(R"({"kind": "point_to_point", "mode": "active_assisted",
      "targets": [[0.1, 0, 0]], "initiation_timeout_s": 0.1})")
                .field,
            "plan.exercises[0].initiation_timeout_s");

  const auto no_corridor = exercise_error(
      R"({"kind": "point_to_point", "mode": "active", "targets": [[0.1, 0, 0]], "corridor_m": 0})");
  EXPECT_EQ(no_corridor.field, "plan.exercises[0].corridor_m");
  EXPECT_TRUE(mentions(no_corridor, "must be greater than 0 m")) << no_corridor.message;
  EXPECT_EQ(exercise_error(R"({"kind": "point_to_point", "mode": "active",
      "targets": [[0.1, 0, 0]], "corridor_m": 0.5})")
                .field,
            "plan.exercises[0].corridor_m");
  EXPECT_EQ(exercise_error(R"({"kind": "point_to_point", "mode": "active",
      "targets": [[0.1, 0, 0]], "stall_s": 0.1})")
                .field,
            "plan.exercises[0].stall_s");
  EXPECT_EQ(exercise_error(R"({"kind": "point_to_point", "mode": "active",
      "targets": [[0.1, 0, 0]], "movement_timeout_s": 5000})")
                .field,
            "plan.exercises[0].movement_timeout_s");
  EXPECT_EQ(exercise_error(R"({"kind": "point_to_point", "targets": [[0.1, 0, 0]],
      "target_radius_m": 0.001})")
                .field,
            "plan.exercises[0].target_radius_m");
}

TEST(PlanJson, TimeMapsFollowTheMode) {
  const auto quadratic = exercise_error(R"({"kind": "point_to_point", "mode": "active_assisted",
      "targets": [[0.1, 0, 0]], "time_map": {"kind": "quadratic", "b_per_s": 1}})");
  EXPECT_EQ(quadratic.field, "plan.exercises[0].time_map.kind");
  EXPECT_TRUE(mentions(quadratic, "general quintic (Fligge eq 6) on the linear clock"))
      << quadratic.message;

  const auto assisted_progress =
      exercise_error(R"({"kind": "point_to_point", "mode": "active_assisted",
      "targets": [[0.1, 0, 0]], "time_map": {"kind": "progress"}})");
  EXPECT_EQ(assisted_progress.field, "plan.exercises[0].time_map.kind");
  EXPECT_TRUE(mentions(assisted_progress, "needs mode \"active\"")) << assisted_progress.message;

  const auto linear = exercise_error(R"({"kind": "point_to_point", "mode": "active",
      "targets": [[0.1, 0, 0]], "time_map": {"kind": "linear"}})");
  EXPECT_EQ(linear.field, "plan.exercises[0].time_map.kind");
  EXPECT_TRUE(mentions(linear, "the active bead follows the patient's progress")) << linear.message;

  EXPECT_EQ(one_exercise(R"({"kind": "point_to_point", "mode": "active", "targets": [[0.1, 0, 0]],
      "time_map": {"kind": "progress"}})")
                .time_map.kind,
            TimeMapKind::progress);
}

TEST(PlanJson, UpAndOverReadsFromToAndHeight) {
  const auto e = one_exercise(R"({"kind": "up_and_over", "from": [0, 0.05, 0],
      "to": [0.12, 0, 0], "height_m": 0.08, "return_to_start": true})");
  EXPECT_EQ(e.kind, ExerciseKind::up_and_over);
  EXPECT_EQ(e.start, Eigen::Vector3d(0, 0.05, 0));
  ASSERT_EQ(e.targets.size(), 1u);
  EXPECT_EQ(e.targets[0], Eigen::Vector3d(0.12, 0, 0));
  EXPECT_DOUBLE_EQ(e.height_m, 0.08);
  EXPECT_EQ(one_exercise(R"({"kind": "up_and_over", "to": [0.12, 0, 0], "height_m": 0.08})").start,
            Eigen::Vector3d::Zero());

  const auto no_height = exercise_error(R"({"kind": "up_and_over", "to": [0.12, 0, 0]})");
  EXPECT_EQ(no_height.field, "plan.exercises[0].height_m");
  EXPECT_EQ(no_height.code, "missing_field");
  EXPECT_EQ(exercise_error(R"({"kind": "up_and_over", "height_m": 0.1})").field,
            "plan.exercises[0].to");
  EXPECT_EQ(exercise_error(R"({"kind": "up_and_over", "to": [0.1, 0, 0], "height_m": 0.5})").field,
            "plan.exercises[0].height_m");
  EXPECT_EQ(
      exercise_error(R"({"kind": "up_and_over", "to": [0.1, 0, 0.3], "height_m": 0.05})").field,
      "plan.exercises[0].to");

  // From z = 0.1 m, 0.15 m up is 0.25 m: above the workspace.
  const auto apex = exercise_error(
      R"({"kind": "up_and_over", "from": [0, 0, 0.1], "to": [0.1, 0, 0.1], "height_m": 0.15})");
  EXPECT_EQ(apex.field, "plan.exercises[0].height_m");
  EXPECT_TRUE(mentions(apex, "apex [0.050, 0.000, 0.250]")) << apex.message;
  EXPECT_TRUE(mentions(apex, "height")) << apex.message;
}

TEST(PlanJson, SuperpositionReadsPartsOrATargetSwitch) {
  // Reach to a shelf: forward, then a lift that starts before the reach ends.
  const auto shelf = one_exercise(R"({"kind": "superposition", "target": [0.12, 0, 0],
      "duration_s": 1.5, "parts": [{"displacement": [0, 0, 0.1], "start_s": 1, "duration_s": 1},
                                   {"displacement": [0.02, 0, 0], "start_s": 1.5}]})");
  EXPECT_EQ(shelf.kind, ExerciseKind::superposition);
  EXPECT_EQ(shelf.start, Eigen::Vector3d::Zero());
  ASSERT_EQ(shelf.targets.size(), 1u);
  EXPECT_EQ(shelf.targets[0], Eigen::Vector3d(0.12, 0, 0));
  ASSERT_EQ(shelf.parts.size(), 2u);
  EXPECT_EQ(shelf.parts[0].displacement, Eigen::Vector3d(0, 0, 0.1));
  EXPECT_DOUBLE_EQ(shelf.parts[0].start_s, 1.0);
  EXPECT_DOUBLE_EQ(shelf.parts[0].duration_s, 1.0);
  EXPECT_DOUBLE_EQ(shelf.parts[1].duration_s, 1.5);  // the exercise's duration_s

  // Flash and Henis: at 0.4 s the target moves from [0.1, 0, 0] to [0, 0.1, 0].
  const auto switched = one_exercise(R"({"kind": "superposition", "mode": "active_assisted",
      "start": [0, 0, 0.02], "target": [0.1, 0, 0], "switch_at_s": 0.4, "new_target": [0, 0.1, 0],
      "duration_s": 1.2})");
  ASSERT_EQ(switched.parts.size(), 1u);
  EXPECT_EQ(switched.parts[0].displacement, Eigen::Vector3d(-0.1, 0.1, 0));
  EXPECT_DOUBLE_EQ(switched.parts[0].start_s, 0.4);
  EXPECT_DOUBLE_EQ(switched.parts[0].duration_s, 1.2);
  EXPECT_EQ(switched.start, Eigen::Vector3d(0, 0, 0.02));

  const auto both = exercise_error(R"({"kind": "superposition", "target": [0.1, 0, 0],
      "switch_at_s": 0.4, "new_target": [0, 0.1, 0],
      "parts": [{"displacement": [0, 0, 0.1], "start_s": 1}]})");
  EXPECT_EQ(both.field, "plan.exercises[0].parts");
  EXPECT_TRUE(mentions(both, "either")) << both.message;
  const auto neither = exercise_error(R"({"kind": "superposition", "target": [0.1, 0, 0]})");
  EXPECT_EQ(neither.field, "plan.exercises[0].parts");
  EXPECT_EQ(neither.code, "missing_field");
  const auto half =
      exercise_error(R"({"kind": "superposition", "target": [0.1, 0, 0], "switch_at_s": 0.4})");
  EXPECT_EQ(half.field, "plan.exercises[0].new_target");
  EXPECT_EQ(half.code, "missing_field");
  EXPECT_EQ(exercise_error(
                R"({"kind": "superposition", "target": [0.1, 0, 0], "new_target": [0, 0.1, 0]})")
                .field,
            "plan.exercises[0].switch_at_s");
  const auto late = exercise_error(R"({"kind": "superposition", "target": [0.1, 0, 0],
      "switch_at_s": 2, "new_target": [0, 0.1, 0], "duration_s": 2})");
  EXPECT_EQ(late.field, "plan.exercises[0].switch_at_s");
  EXPECT_TRUE(mentions(late, "before duration_s")) << late.message;
  EXPECT_EQ(exercise_error(R"({"kind": "superposition", "target": [0.1, 0, 0],
      "switch_at_s": 0.4, "new_target": [0, 0.5, 0]})")
                .field,
            "plan.exercises[0].new_target");
  EXPECT_EQ(
      exercise_error(R"({"kind": "superposition", "target": [0.1, 0, 0], "parts": []})").field,
      "plan.exercises[0].parts");
  EXPECT_EQ(exercise_error(R"({"kind": "superposition", "target": [0.1, 0, 0],
      "parts": [{"displacement": [0, 0, 0.1], "start_s": 1, "speed": 2}]})")
                .field,
            "plan.exercises[0].parts[0].speed");
  EXPECT_EQ(exercise_error(R"({"kind": "superposition", "target": [0.1, 0, 0],
      "parts": [{"displacement": [0, 0, 0.1]}]})")
                .field,
            "plan.exercises[0].parts[0].start_s");
  EXPECT_EQ(exercise_error(R"({"kind": "superposition", "target": [0.1, 0, 0],
      "parts": [{"displacement": [0, 0, 0.1], "start_s": 61}]})")
                .field,
            "plan.exercises[0].parts[0].start_s");

  // In active mode the bead follows the patient along the whole superposed path.
  auto active = plan_from_json(json::parse(R"({"exercises": [{"kind": "superposition",
      "mode": "active", "target": [0.1, 0, 0],
      "parts": [{"displacement": [0, 0, 0.1], "start_s": 1}]}]})"),
                               "plan", engine::RobotConfig{});
  ASSERT_TRUE(active.ok()) << active.error().message;
  EXPECT_EQ(active->exercises[0].time_map.kind, engine::TimeMapKind::progress);

  // A lift of 0.25 m from z = 0 ends above the workspace: the sampled path says when.
  const auto too_high = exercise_error(R"({"kind": "superposition", "target": [0.1, 0, 0],
      "parts": [{"displacement": [0, 0, 0.25], "start_s": 1}]})");
  EXPECT_EQ(too_high.field, "plan.exercises[0]");
  EXPECT_TRUE(mentions(too_high, "the path to target with its parts leaves the workspace at t = "))
      << too_high.message;
}

TEST(PlanJson, ForkReadsItsTargets) {
  const auto e = one_exercise(R"({"kind": "fork", "mode": "active_assisted",
      "targets": [[0.1, 0, 0], [0, 0.1, 0], [0, -0.1, 0.05]], "force_threshold_n": 4,
      "initiation_timeout_s": 5, "return_to_start": true})");
  EXPECT_EQ(e.kind, ExerciseKind::fork);
  EXPECT_EQ(e.targets.size(), 3u);
  EXPECT_DOUBLE_EQ(e.force_threshold_n, 4.0);
  EXPECT_DOUBLE_EQ(e.initiation_timeout_s, 5.0);
  const auto active = one_exercise(R"({"kind": "fork", "mode": "active",
      "targets": [[0.1, 0, 0], [0, 0.1, 0]], "force_threshold_n": 2, "corridor_m": 0.03})");
  EXPECT_DOUBLE_EQ(active.force_threshold_n, 2.0);
  EXPECT_DOUBLE_EQ(active.corridor_m, 0.03);
  EXPECT_EQ(active.time_map.kind, TimeMapKind::progress);

  const auto passive = exercise_error(R"({"kind": "fork", "targets": [[0.1, 0, 0], [0, 0.1, 0]]})");
  EXPECT_EQ(passive.field, "plan.exercises[0].mode");
  EXPECT_TRUE(mentions(passive, "the patient chooses")) << passive.message;

  const auto one =
      exercise_error(R"({"kind": "fork", "mode": "active", "targets": [[0.1, 0, 0]]})");
  EXPECT_EQ(one.field, "plan.exercises[0].targets");
  EXPECT_TRUE(mentions(one, "a fork offers at least two targets")) << one.message;
  EXPECT_EQ(exercise_error(R"({"kind": "fork", "mode": "active",
      "targets": [[0.1,0,0], [-0.1,0,0], [0,0.1,0], [0,-0.1,0], [0,0,0.1], [0,0,-0.1],
                  [0.1,0.1,0.1], [-0.1,-0.1,-0.1], [0.1,-0.1,0.1]]})")
                .field,
            "plan.exercises[0].targets");

  // atan(0.02 / 0.1) = 11.3 degrees apart.
  const auto close = exercise_error(R"({"kind": "fork", "mode": "active_assisted",
      "targets": [[0.1, 0, 0], [0, 0.1, 0], [0.1, 0.02, 0]]})");
  EXPECT_EQ(close.field, "plan.exercises[0].targets[2]");
  EXPECT_EQ(close.message,
            "plan.exercises[0].targets[2] is 11.3\u00b0 from targets[0] as seen from start; a fork "
            "needs at least 20\u00b0 between targets or the choice is ambiguous");

  const auto at_start = exercise_error(R"({"kind": "fork", "mode": "active_assisted",
      "start": [0.05, 0, 0], "targets": [[0.1, 0, 0], [0.05, 0, 0]]})");
  EXPECT_EQ(at_start.field, "plan.exercises[0].targets[1]");
  EXPECT_TRUE(mentions(at_start, "from start")) << at_start.message;
  EXPECT_EQ(exercise_error(R"({"kind": "fork", "mode": "active_assisted",
      "targets": [[0.1, 0, 0], [0, 0.6, 0]]})")
                .field,
            "plan.exercises[0].targets[1]");
}

TEST(PlanJson, InterceptReadsItsLaunch) {
  const auto e = one_exercise(R"({"kind": "intercept", "mode": "active", )" + std::string(kLaunch) +
                              R"(, "return_to_start": true})");
  EXPECT_EQ(e.kind, ExerciseKind::intercept);
  EXPECT_TRUE(e.targets.empty());
  EXPECT_EQ(e.launch.position, Eigen::Vector3d(-1, 0, 0.1));
  EXPECT_EQ(e.launch.velocity, Eigen::Vector3d(2, 0, 2.5));
  EXPECT_DOUBLE_EQ(e.duration_s, 2.0);
  EXPECT_EQ(e.time_map.kind, TimeMapKind::progress);  // of the return

  EXPECT_EQ(exercise_error(R"({"kind": "intercept"})").field, "plan.exercises[0].launch");
  EXPECT_EQ(exercise_error(R"({"kind": "intercept", "launch": {"position": [-1, 0, 0]}})").field,
            "plan.exercises[0].launch.velocity");
  EXPECT_EQ(exercise_error(R"({"kind": "intercept",
      "launch": {"position": [-1, 0, 0], "velocity": [1, 0, 0], "spin": 3}})")
                .field,
            "plan.exercises[0].launch.spin");
  EXPECT_EQ(exercise_error(R"({"kind": "intercept",
      "launch": {"position": [6, 0, 0], "velocity": [-1, 0, 0]}})")
                .field,
            "plan.exercises[0].launch.position");
  EXPECT_EQ(exercise_error(R"({"kind": "intercept",
      "launch": {"position": [-1, 0, 0], "velocity": [11, 0, 0]}})")
                .field,
            "plan.exercises[0].launch.velocity");

  // Dropped outside the workspace.
  const auto dropped = exercise_error(
      R"({"kind": "intercept", "launch": {"position": [-1, 0, 0], "velocity": [0, 0, 0]}})");
  EXPECT_EQ(dropped.field, "plan.exercises[0].launch");
  EXPECT_TRUE(mentions(dropped, "the ball never enters the workspace within duration_s (2 s)"))
      << dropped.message;
  // In play for 0.4 s: gone before the ball arrives.
  const auto short_play =
      exercise_error(R"({"kind": "intercept", "duration_s": 0.4, )" + std::string(kLaunch) + "}");
  EXPECT_EQ(short_play.field, "plan.exercises[0].launch");
  EXPECT_TRUE(mentions(short_play, "after its launch")) << short_play.message;
}

TEST(PlanJson, PlannedPathsMustStayInTheWorkspace) {
  // Both targets are 0.30 m from the column, but the straight reach between them passes it at
  // 0.27 m: inside the inner limit (0.28 m, plus the 0.01 m wall band).
  const auto inner = plan_error(R"({"exercises": [{"kind": "point_to_point",
      "targets": [[0.19, 0.13, 0], [0.19, -0.13, 0]]}]})");
  EXPECT_EQ(inner.field, "plan.exercises[0]");
  EXPECT_TRUE(mentions(inner,
                       "plan.exercises[0]: the path to targets[1] leaves the workspace at "
                       "t = "))
      << inner.message;
  EXPECT_TRUE(mentions(inner, "from the robot's column axis")) << inner.message;

  // The next exercise starts where the fork's second target, not its first, has no straight way.
  const auto after_fork = plan_error(R"({"exercises": [
      {"kind": "fork", "mode": "active_assisted", "targets": [[0.1, 0, 0], [0.19, -0.13, 0]]},
      {"kind": "point_to_point", "start": [0.19, 0.13, 0], "targets": [[0.1, 0.05, 0]]}]})");
  EXPECT_EQ(after_fork.field, "plan.exercises[1]");
  EXPECT_TRUE(mentions(after_fork, "the move to its start from exercises[0].targets[1] leaves"))
      << after_fork.message;
}

TEST(PlanJson, EveryKindAndModeRoundTrips) {
  const std::vector<std::string> exercises = {
      R"({"kind": "point_to_point", "targets": [[0.1, 0, 0], [0, 0.1, 0.05]],
          "time_map": {"kind": "quadratic", "b_per_s": 0.5}, "repetitions": 2, "rest_s": 1})",
      R"({"kind": "point_to_point", "mode": "active_assisted", "start": [0.01, 0.02, 0.03],
          "targets": [[0.1, 0, 0]], "force_threshold_n": 4.5, "initiation_timeout_s": 3,
          "target_radius_m": 0.015, "return_to_start": true})",
      R"({"kind": "point_to_point", "mode": "active", "targets": [[0.1, 0, 0]],
          "corridor_m": 0.04, "stall_s": 2, "movement_timeout_s": 60, "assistance": 0.5})",
      R"({"kind": "up_and_over", "from": [0, 0, 0], "to": [0.12, 0, 0], "height_m": 0.08})",
      R"({"kind": "up_and_over", "mode": "active_assisted", "to": [0.12, 0, 0], "height_m": 0.05,
          "return_to_start": true, "repetitions": 3})",
      R"({"kind": "up_and_over", "mode": "active", "from": [0, 0.05, 0], "to": [0.12, 0, 0],
          "height_m": 0.1, "corridor_m": 0.01})",
      R"({"kind": "superposition", "target": [0.12, 0, 0], "duration_s": 1.5,
          "parts": [{"displacement": [0, 0, 0.1], "start_s": 1, "duration_s": 1}]})",
      R"({"kind": "superposition", "mode": "active_assisted", "target": [0.1, 0, 0],
          "switch_at_s": 0.3, "new_target": [0.03, 0.07, 0.01], "duration_s": 1.1})",
      R"({"kind": "superposition", "target": [0.1, 0, 0], "switch_at_s": 0.7,
          "new_target": [0, 0.1, 0], "time_map": {"kind": "quadratic", "b_per_s": 1}})",
      R"({"kind": "fork", "mode": "active_assisted", "targets": [[0.1, 0, 0], [0, 0.1, 0]],
          "return_to_start": true, "repetitions": 2})",
      R"({"kind": "fork", "mode": "active", "start": [0, 0, 0.01],
          "targets": [[0.1, 0, 0], [0, 0.1, 0], [0, -0.1, 0]], "force_threshold_n": 6})",
      R"({"kind": "intercept", )" + std::string(kLaunch) + "}",
      R"({"kind": "intercept", "mode": "active_assisted", "duration_s": 1.5, )" +
          std::string(kLaunch) + R"(, "return_to_start": true})",
      R"({"kind": "intercept", "mode": "active", "start": [0, 0.02, 0], )" + std::string(kLaunch) +
          "}",
  };
  for (const std::string& exercise : exercises) {
    SCOPED_TRACE(exercise);
    auto plan = plan_from_json(json::parse(R"({"exercises": [)" + exercise + "]}"), "plan",
                               engine::RobotConfig{});
    ASSERT_TRUE(plan.ok()) << plan.error().message;
    const json written = plan_to_json(*plan);
    auto again = plan_from_json(written, "plan", engine::RobotConfig{});
    ASSERT_TRUE(again.ok()) << again.error().message << "\n" << written.dump();
    ASSERT_EQ(again->exercises.size(), 1u);
    expect_same(plan->exercises[0], again->exercises[0]);
    EXPECT_EQ(plan_to_json(*again), written);
  }

  // The whole list as one plan, in order.
  std::string all;
  for (const std::string& exercise : exercises) all += (all.empty() ? "" : ", ") + exercise;
  auto plan =
      plan_from_json(json::parse(R"({"exercises": [)" + all + "]}"), "plan", engine::RobotConfig{});
  ASSERT_TRUE(plan.ok()) << plan.error().message;
  auto again = plan_from_json(plan_to_json(*plan), "plan", engine::RobotConfig{});
  ASSERT_TRUE(again.ok()) << again.error().message;
  ASSERT_EQ(again->exercises.size(), exercises.size());
  for (std::size_t i = 0; i < exercises.size(); ++i)
    expect_same(plan->exercises[i], again->exercises[i]);
}

TEST(PlanJson, WritesOnlyTheFieldsOfTheKindAndMode) {
  auto plan = plan_from_json(json::parse(R"({"exercises": [
      {"kind": "up_and_over", "mode": "active", "to": [0.12, 0, 0], "height_m": 0.08},
      {"kind": "intercept", "mode": "active_assisted", )" +
                                         std::string(kLaunch) + R"(}]})"),
                             "plan", engine::RobotConfig{});
  ASSERT_TRUE(plan.ok()) << plan.error().message;
  const json written = plan_to_json(*plan);
  const json& over = written["exercises"][0];
  EXPECT_EQ(over["from"], json::parse("[0, 0, 0]"));
  EXPECT_EQ(over["to"], json::parse("[0.12, 0, 0]"));
  EXPECT_FALSE(over.contains("start"));
  EXPECT_FALSE(over.contains("targets"));
  EXPECT_FALSE(over.contains("force_threshold_n"));
  EXPECT_EQ(over["time_map"], json::parse(R"({"kind": "progress"})"));
  EXPECT_DOUBLE_EQ(over["corridor_m"].get<double>(), 0.02);
  const json& intercept = written["exercises"][1];
  EXPECT_EQ(intercept["launch"],
            json::parse(R"({"position": [-1, 0, 0.1], "velocity": [2, 0, 2.5]})"));
  EXPECT_FALSE(intercept.contains("targets"));
  EXPECT_FALSE(intercept.contains("corridor_m"));
  EXPECT_FALSE(intercept.contains("movement_timeout_s"));
}

}  // namespace
}  // namespace bead::server

namespace bead::server {
namespace {

TEST(PlanJson, ThePlansForceCapIsTheSessionsAndBoundedByTheDevice) {
  auto plan = plan_from_json(json::parse(R"({"force_cap_n": 30, "exercises": [
      {"kind": "point_to_point", "targets": [[0.1, 0, 0]]}]})"),
                             "plan", engine::RobotConfig{});
  ASSERT_TRUE(plan.ok()) << plan.error().message;
  EXPECT_DOUBLE_EQ(plan->force_cap_n, 30.0);
  EXPECT_DOUBLE_EQ(plan_to_json(*plan)["force_cap_n"].get<double>(), 30.0);
  EXPECT_EQ(plan_error(R"({"force_cap_n": 150, "exercises": [
      {"kind": "point_to_point", "targets": [[0.1, 0, 0]]}]})")
                .field,
            "plan.force_cap_n");
}

}  // namespace
}  // namespace bead::server

namespace bead::server {
namespace {

TEST(PlanJson, ReviewedGapsAreRefused) {
  // The initiating threshold must be below the plan's own cap too.
  const auto below_plan_cap = plan_error(R"({"force_cap_n": 2, "exercises": [{"kind":
      "point_to_point", "mode": "active_assisted", "targets": [[0.1, 0, 0]]}]})");
  EXPECT_EQ(below_plan_cap.field, "plan.exercises[0].force_threshold_n");
  EXPECT_NE(below_plan_cap.message.find("the plan's force_cap_n"), std::string::npos)
      << below_plan_cap.message;
  // An assisted single target at its start gives no direction to push toward.
  EXPECT_EQ(plan_error(R"({"exercises": [{"kind": "point_to_point", "mode": "active_assisted",
      "start": [0.05, 0, 0], "targets": [[0.06, 0, 0]]}]})")
                .field,
            "plan.exercises[0].targets[0]");
  // A ball met too soon for the robot to get there under its speed cap.
  const auto fast = plan_error(R"({"exercises": [{"kind": "intercept", "start": [0, -0.15, -0.1],
      "launch": {"position": [0, 0.45, -0.01], "velocity": [0, -1, 1.5]}, "duration_s": 2}]})");
  EXPECT_EQ(fast.field, "plan.exercises[0].launch");
  EXPECT_NE(fast.message.find("speed cap"), std::string::npos) << fast.message;
  // Too many movements is refused without expanding them all.
  std::string many = R"({"exercises": [)";
  for (int i = 0; i < 20; ++i) {
    many += std::string(i ? "," : "") + R"({"kind": "point_to_point", "targets": [)" +
            std::string("[0.1, 0, 0],[0, 0.1, 0]") +
            R"(], "return_to_start": true, "repetitions": 100})";
  }
  many += "]}";
  const auto too_many = plan_error(many);
  EXPECT_EQ(too_many.field, "plan.exercises");
  EXPECT_NE(too_many.message.find("more than 2000"), std::string::npos) << too_many.message;
}

TEST(PlanJson, AHugeUnknownKeyOrKindGivesAShortMessage) {
  const std::string huge(500'000, 'k');
  const auto key =
      plan_error(R"({"exercises": [{"kind": "point_to_point", "targets": [[0.12, 0, 0]], ")" +
                 huge + R"(": 1}]})");
  EXPECT_EQ(key.code, "unknown_field");
  EXPECT_EQ(key.field, "plan.exercises[0]." + std::string(40, 'k') + "…");
  EXPECT_LT(key.message.size(), 400u) << key.message;
  const auto kind = plan_error(R"({"exercises": [{"kind": ")" + huge + R"("}]})");
  EXPECT_EQ(kind.field, "plan.exercises[0].kind");
  EXPECT_LT(kind.message.size(), 200u) << kind.message;
}

}  // namespace
}  // namespace bead::server
