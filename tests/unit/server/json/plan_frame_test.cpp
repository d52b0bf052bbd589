#include "server/json/plan_frame.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "server/json/plan_json.hpp"

namespace bead::server {
namespace {

using nlohmann::json;

// A patient's reach: centred a little forward and to the right, 15 cm forward and back, 10 cm
// to each side, 8 cm up and down.
engine::ReachWorkspace patient_reach() {
  engine::ReachWorkspace w;
  w.centre = Eigen::Vector3d(0.01, 0.02, 0.0);
  w.axes = Eigen::Matrix3d::Identity();
  w.semi_axes_m = Eigen::Vector3d(0.15, 0.10, 0.08);
  return w;
}

// The ellipsoid's radius along the unit direction d (independently of reach_along).
double radius_along(const Eigen::Vector3d& d) {
  return 1.0 / std::sqrt(std::pow(d.x() / 0.15, 2) + std::pow(d.y() / 0.10, 2) +
                         std::pow(d.z() / 0.08, 2));
}

PatientFrame frame_of(const engine::ReachWorkspace* w, engine::PlanArm arm, bool calibrated) {
  PatientFrame f;
  f.workspace = w;
  f.arm = arm;
  f.calibrated = calibrated;
  f.calibrate_hint = "patient 3 has no reach calibration yet: calibrate their reach first";
  return f;
}

FramedPlan framed(const json& plan, const PatientFrame& frame) {
  auto f = frame_plan_json(plan, "plan", frame);
  EXPECT_TRUE(f.ok()) << (f.ok() ? "" : f.error().field + ": " + f.error().message);
  return f.ok() ? std::move(*f) : FramedPlan{};
}

engine::Error frame_error(const json& plan, const PatientFrame& frame) {
  auto f = frame_plan_json(plan, "plan", frame);
  EXPECT_FALSE(f.ok()) << plan.dump();
  return f.ok() ? engine::Error{} : f.error();
}

Eigen::Vector3d point(const json& j) {
  EXPECT_TRUE(j.is_array() && j.size() == 3) << j.dump();
  if (!j.is_array() || j.size() != 3) return Eigen::Vector3d::Constant(std::nan(""));
  return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()};
}

void expect_point(const json& j, const Eigen::Vector3d& expected) {
  EXPECT_NEAR((point(j) - expected).norm(), 0.0, 1e-12)
      << j.dump() << " vs " << expected.transpose();
}

bool mentions(const engine::Error& e, const std::string& phrase) {
  return e.message.find(phrase) != std::string::npos;
}

// A right-arm plan with every kind of point: places (start, targets, target, from/to), a
// superposition's displacement, an intercept's launch.
json right_arm_plan() {
  return json::parse(R"({"arm": "right", "exercises": [
      {"kind": "point_to_point", "start": [0.0, 0.03, 0.0],
       "targets": [[0.1, 0.05, 0.02], [0.05, -0.04, 0.0]]},
      {"kind": "superposition", "target": [0.1, 0.04, 0.0],
       "parts": [{"displacement": [0.0, 0.03, 0.05], "start_s": 1}]},
      {"kind": "fork", "mode": "active_assisted", "targets": [[0.1, -0.06, 0], [0.1, 0.06, 0.01]]},
      {"kind": "up_and_over", "from": [0.0, 0.05, 0.0], "to": [0.1, -0.02, 0.0], "height_m": 0.05},
      {"kind": "intercept", "mode": "active",
       "launch": {"position": [-1, 0.05, 0.1], "velocity": [2, -0.05, 2.5]}}]})");
}

TEST(PlanFrame, APlanForTheOtherArmIsMirrored) {
  const json plan = right_arm_plan();
  const FramedPlan f = framed(plan, frame_of(nullptr, engine::PlanArm::left, false));
  EXPECT_TRUE(f.mirrored);
  EXPECT_TRUE(f.changed());
  EXPECT_EQ(f.resolved_places, 0);
  EXPECT_TRUE(f.warnings.empty());
  EXPECT_FALSE(f.reach.has_value());
  const json& j = f.plan;
  EXPECT_EQ(j["arm"], "left");
  const json& e = j["exercises"];
  expect_point(e[0]["start"], {0.0, -0.03, 0.0});
  expect_point(e[0]["targets"][0], {0.1, -0.05, 0.02});
  expect_point(e[0]["targets"][1], {0.05, 0.04, 0.0});
  expect_point(e[1]["target"], {0.1, -0.04, 0.0});
  expect_point(e[1]["parts"][0]["displacement"], {0.0, -0.03, 0.05});
  EXPECT_EQ(e[1]["parts"][0]["start_s"], 1);
  expect_point(e[2]["targets"][0], {0.1, 0.06, 0.0});
  expect_point(e[2]["targets"][1], {0.1, -0.06, 0.01});
  expect_point(e[3]["from"], {0.0, -0.05, 0.0});
  expect_point(e[3]["to"], {0.1, 0.02, 0.0});
  expect_point(e[4]["launch"]["position"], {-1.0, -0.05, 0.1});
  expect_point(e[4]["launch"]["velocity"], {2.0, 0.05, 2.5});
  // Nothing else changes.
  EXPECT_EQ(e[3]["height_m"], 0.05);
  EXPECT_EQ(e[2]["mode"], "active_assisted");
  EXPECT_EQ(e.size(), plan["exercises"].size());
  // The input is not changed.
  EXPECT_EQ(plan, right_arm_plan());

  // Mirrored twice is the plan again.
  const FramedPlan back = framed(f.plan, frame_of(nullptr, engine::PlanArm::right, false));
  EXPECT_TRUE(back.mirrored);
  EXPECT_EQ(back.plan, plan);
}

TEST(PlanFrame, APlanForTheSameArmOrAnUnknownOneIsUnchanged) {
  const json plan = right_arm_plan();
  for (engine::PlanArm arm : {engine::PlanArm::right, engine::PlanArm::unspecified}) {
    const FramedPlan f = framed(plan, frame_of(nullptr, arm, false));
    EXPECT_FALSE(f.mirrored);
    EXPECT_FALSE(f.changed());
    EXPECT_EQ(f.plan, plan);
  }
  // A plan made for no arm in particular runs as written.
  json any = plan;
  any.erase("arm");
  const FramedPlan f = framed(any, frame_of(nullptr, engine::PlanArm::left, false));
  EXPECT_FALSE(f.mirrored);
  EXPECT_EQ(f.plan, any);
  // What is not a plan's shape is left to the plan's reader.
  for (const char* text : {R"([1, 2])", R"({"arm": "right"})", R"({"exercises": 3})"}) {
    const FramedPlan odd =
        framed(json::parse(text), frame_of(nullptr, engine::PlanArm::left, false));
    EXPECT_EQ(odd.resolved_places, 0) << text;
  }
}

json one_place(const json& place) {
  return {{"exercises", json::array({{{"kind", "point_to_point"}, {"targets", {place}}}})}};
}

TEST(PlanFrame, PlacesRelativeToTheReachResolveAlongTheirDirection) {
  const engine::ReachWorkspace w = patient_reach();
  const PatientFrame frame = frame_of(&w, engine::PlanArm::unspecified, true);
  const json plan = json::parse(R"({"exercises": [{"kind": "point_to_point",
      "start": {"reach_percent": 0},
      "targets": [{"reach_percent": 80, "direction": "forward-right"},
                  {"reach_percent": 100, "direction": "up"},
                  {"reach_percent": 50, "direction": "back-left-down"},
                  {"reach_percent": 60, "direction": [0, 1, 1]},
                  {"reach_percent": 0, "direction": "left"},
                  [0.05, 0.0, 0.0]]}]})");
  const FramedPlan f = framed(plan, frame);
  EXPECT_EQ(f.resolved_places, 6);
  EXPECT_FALSE(f.mirrored);
  EXPECT_TRUE(f.changed());
  ASSERT_TRUE(f.reach.has_value());
  EXPECT_EQ(f.reach->centre, w.centre);
  EXPECT_TRUE(f.calibrated);
  const json& e = f.plan["exercises"][0];
  expect_point(e["start"], w.centre);
  const Eigen::Vector3d forward_right = Eigen::Vector3d(1, 1, 0).normalized();
  expect_point(e["targets"][0], w.centre + 0.8 * radius_along(forward_right) * forward_right);
  expect_point(e["targets"][1], w.centre + Eigen::Vector3d(0, 0, 0.08));
  const Eigen::Vector3d back_left_down = Eigen::Vector3d(-1, -1, -1).normalized();
  expect_point(e["targets"][2], w.centre + 0.5 * radius_along(back_left_down) * back_left_down);
  const Eigen::Vector3d right_up = Eigen::Vector3d(0, 1, 1).normalized();
  expect_point(e["targets"][3], w.centre + 0.6 * radius_along(right_up) * right_up);
  expect_point(e["targets"][4], w.centre);
  expect_point(e["targets"][5], {0.05, 0.0, 0.0});  // absolute: as given
  // Inside the reach: no warnings.
  EXPECT_TRUE(f.warnings.empty()) << warnings_json(f.warnings).dump();

  // The distance is the patient's own: the same share of another reach is elsewhere.
  engine::ReachWorkspace wide = w;
  wide.semi_axes_m = Eigen::Vector3d(0.15, 0.2, 0.08);
  const FramedPlan other = framed(plan, frame_of(&wide, engine::PlanArm::unspecified, true));
  EXPECT_GT(point(other.plan["exercises"][0]["targets"][0]).y(), point(e["targets"][0]).y() + 0.01);
}

TEST(PlanFrame, AMirroredPlansRelativeDirectionsSwapLeftAndRight) {
  const engine::ReachWorkspace w = patient_reach();
  const PatientFrame left_patient = frame_of(&w, engine::PlanArm::left, true);
  const json plan = json::parse(R"({"arm": "right", "exercises": [{"kind": "point_to_point",
      "start": [0.0, 0.04, 0.0],
      "targets": [{"reach_percent": 80, "direction": "forward-right"},
                  {"reach_percent": 50, "direction": "left"},
                  {"reach_percent": 60, "direction": [1, 1, 0]}]}]})");
  const FramedPlan f = framed(plan, left_patient);
  EXPECT_TRUE(f.mirrored);
  EXPECT_EQ(f.resolved_places, 3);
  EXPECT_EQ(f.plan["arm"], "left");
  const json& e = f.plan["exercises"][0];
  expect_point(e["start"], {0.0, -0.04, 0.0});
  // The patient's own reach (not mirrored), along the mirrored direction.
  const Eigen::Vector3d forward_left = Eigen::Vector3d(1, -1, 0).normalized();
  expect_point(e["targets"][0], w.centre + 0.8 * radius_along(forward_left) * forward_left);
  expect_point(e["targets"][1], w.centre + Eigen::Vector3d(0, 0.5 * 0.10, 0));
  expect_point(e["targets"][2], w.centre + 0.6 * radius_along(forward_left) * forward_left);
}

TEST(PlanFrame, ARelativePlaceThatIsNotOneIsRefusedNamingTheField) {
  const engine::ReachWorkspace w = patient_reach();
  const PatientFrame frame = frame_of(&w, engine::PlanArm::unspecified, true);
  const std::string at = "plan.exercises[0].targets[0]";

  const auto unknown =
      frame_error(one_place({{"reach_percent", 50}, {"direction", "forwards"}}), frame);
  EXPECT_EQ(unknown.code, engine::ErrorCode::invalid_field);
  EXPECT_EQ(unknown.field, at + ".direction");
  EXPECT_TRUE(mentions(unknown, "\"forwards\"")) << unknown.message;
  EXPECT_TRUE(mentions(unknown, "forward, back, left, right, up, down")) << unknown.message;
  EXPECT_EQ(frame_error(one_place({{"reach_percent", 50}, {"direction", "forward-"}}), frame).field,
            at + ".direction");
  EXPECT_EQ(frame_error(one_place({{"reach_percent", 50}, {"direction", 3}}), frame).field,
            at + ".direction");
  EXPECT_EQ(frame_error(one_place({{"reach_percent", 50}, {"direction", {1, 0}}}), frame).field,
            at + ".direction");

  const auto cancel =
      frame_error(one_place({{"reach_percent", 50}, {"direction", "left-right"}}), frame);
  EXPECT_EQ(cancel.field, at + ".direction");
  EXPECT_TRUE(mentions(cancel, "cancel")) << cancel.message;
  EXPECT_EQ(frame_error(one_place({{"reach_percent", 50}, {"direction", {0, 0, 0}}}), frame).field,
            at + ".direction");

  const auto far = frame_error(one_place({{"reach_percent", 151}, {"direction", "up"}}), frame);
  EXPECT_EQ(far.field, at + ".reach_percent");
  EXPECT_EQ(far.code, engine::ErrorCode::invalid_field);
  EXPECT_TRUE(
      framed(one_place({{"reach_percent", 150}, {"direction", "up"}}), frame).plan.is_object());
  EXPECT_EQ(frame_error(one_place({{"reach_percent", -1}, {"direction", "up"}}), frame).field,
            at + ".reach_percent");
  EXPECT_EQ(frame_error(one_place({{"reach_percent", "80"}, {"direction", "up"}}), frame).field,
            at + ".reach_percent");

  const auto which_way = frame_error(one_place({{"reach_percent", 40}}), frame);
  EXPECT_EQ(which_way.field, at + ".direction");
  EXPECT_TRUE(mentions(which_way, "required")) << which_way.message;

  const auto no_share = frame_error(one_place({{"direction", "up"}}), frame);
  EXPECT_EQ(no_share.field, at + ".reach_percent");
  EXPECT_EQ(no_share.code, engine::ErrorCode::missing_field);

  const auto extra = frame_error(
      one_place({{"reach_percent", 40}, {"direction", "up"}, {"distance_m", 0.1}}), frame);
  EXPECT_EQ(extra.field, at + ".distance_m");
  EXPECT_EQ(extra.code, engine::ErrorCode::unknown_field);

  // Under another path and in a later exercise.
  json later = right_arm_plan();
  later["exercises"][1]["target"] = {{"reach_percent", 40}, {"direction", "sideways"}};
  auto e = frame_plan_json(later, "", frame);
  ASSERT_FALSE(e.ok());
  EXPECT_EQ(e.error().field, "exercises[1].target.direction");
}

TEST(PlanFrame, ARelativePlaceWithoutAReachSaysHowToCalibrate) {
  const PatientFrame frame = frame_of(nullptr, engine::PlanArm::unspecified, false);
  json plan = right_arm_plan();
  plan["exercises"][0]["targets"][1] = {{"reach_percent", 80}, {"direction", "forward"}};
  const auto e = frame_error(plan, frame);
  EXPECT_EQ(e.field, "plan.exercises[0].targets[1]");
  EXPECT_EQ(e.code, engine::ErrorCode::invalid_field);
  EXPECT_TRUE(mentions(e, frame.calibrate_hint)) << e.message;
  // Places in metres need no reach.
  EXPECT_TRUE(frame_plan_json(right_arm_plan(), "plan", frame).ok());
}

TEST(PlanFrame, PlacesBeyondACalibratedReachAreWarnedOf) {
  const engine::ReachWorkspace w = patient_reach();
  const json plan = json::parse(R"({"exercises": [{"kind": "point_to_point",
      "start": [0.01, 0.17, 0.0],
      "targets": [{"reach_percent": 100, "direction": "forward"},
                  {"reach_percent": 150, "direction": "forward"},
                  [0.165, 0.02, 0.0],
                  [0.01, 0.02, 0.1]]}]})");
  const FramedPlan f = framed(plan, frame_of(&w, engine::PlanArm::unspecified, true));
  EXPECT_EQ(f.resolved_places, 2);
  // start: 5 cm beyond to the side; targets[1]: 7.5 cm beyond forward; targets[2]: 0.5 cm beyond
  // (not warned of); targets[3]: 2 cm above.
  ASSERT_EQ(f.warnings.size(), 3u) << warnings_json(f.warnings).dump();
  EXPECT_EQ(f.warnings[0].field, "plan.exercises[0].start");
  EXPECT_NE(f.warnings[0].message.find("5.0 cm beyond the patient's calibrated reach"),
            std::string::npos)
      << f.warnings[0].message;
  EXPECT_EQ(f.warnings[1].field, "plan.exercises[0].targets[1]");
  EXPECT_NE(f.warnings[1].message.find("7.5 cm"), std::string::npos) << f.warnings[1].message;
  EXPECT_EQ(f.warnings[2].field, "plan.exercises[0].targets[3]");
  EXPECT_NE(f.warnings[2].message.find("2.0 cm"), std::string::npos) << f.warnings[2].message;
  const json listed = warnings_json(f.warnings);
  ASSERT_EQ(listed.size(), 3u);
  EXPECT_EQ(listed[1]["field"], "plan.exercises[0].targets[1]");
  EXPECT_EQ(listed[1]["message"], f.warnings[1].message);
  EXPECT_EQ(warnings_json({}), json::array());

  // A reach that is not the patient's own (the nominal one) warns of nothing.
  const FramedPlan nominal = framed(plan, frame_of(&w, engine::PlanArm::unspecified, false));
  EXPECT_TRUE(nominal.warnings.empty());
  EXPECT_FALSE(nominal.calibrated);
  EXPECT_EQ(nominal.resolved_places, 2);

  // Mirrored places are checked where they end up: [0.01, -0.17, 0] is 19 cm to the left of a
  // centre 2 cm to the right, 9 cm beyond.
  json right = plan;
  right["arm"] = "right";
  const FramedPlan mirrored = framed(right, frame_of(&w, engine::PlanArm::left, true));
  ASSERT_FALSE(mirrored.warnings.empty());
  EXPECT_EQ(mirrored.warnings[0].field, "plan.exercises[0].start");
  EXPECT_NE(mirrored.warnings[0].message.find("9.0 cm"), std::string::npos)
      << mirrored.warnings[0].message;
}

TEST(PlanFrame, AFramedPlanLoads) {
  const engine::ReachWorkspace w = patient_reach();
  json plan = right_arm_plan();
  plan["exercises"][0]["targets"][1] = {{"reach_percent", 80}, {"direction", "forward-right"}};
  plan["exercises"][2]["targets"] =
      json::parse(R"([{"reach_percent": 70, "direction": "forward-left"},
                      {"reach_percent": 70, "direction": "forward-right"}])");
  const FramedPlan f = framed(plan, frame_of(&w, engine::PlanArm::left, true));
  EXPECT_TRUE(f.mirrored);
  EXPECT_EQ(f.resolved_places, 3);
  auto loaded = load_plan_json(f.plan, "plan", engine::RobotConfig{});
  ASSERT_TRUE(loaded.ok()) << loaded.error().field << ": " << loaded.error().message;
  EXPECT_EQ(loaded->plan.arm, engine::PlanArm::left);
  ASSERT_EQ(loaded->plan.exercises.size(), 5u);
  const auto& reach = loaded->plan.exercises[0];
  ASSERT_EQ(reach.targets.size(), 2u);
  EXPECT_NEAR((reach.targets[0] - Eigen::Vector3d(0.1, -0.05, 0.02)).norm(), 0.0, 1e-12);
  const Eigen::Vector3d forward_left = Eigen::Vector3d(1, -1, 0).normalized();
  EXPECT_NEAR(
      (reach.targets[1] - (w.centre + 0.8 * radius_along(forward_left) * forward_left)).norm(), 0.0,
      1e-12);
  EXPECT_NEAR((loaded->plan.exercises[4].launch.velocity - Eigen::Vector3d(2, 0.05, 2.5)).norm(),
              0.0, 1e-12);
  EXPECT_FALSE(loaded->schedule.movements.empty());
  // And the plan as written (for the right arm) loads too, as a right-arm plan.
  auto as_written = load_plan_json(framed(plan, frame_of(&w, engine::PlanArm::right, true)).plan,
                                   "plan", engine::RobotConfig{});
  ASSERT_TRUE(as_written.ok()) << as_written.error().field << ": " << as_written.error().message;
  EXPECT_EQ(as_written->plan.arm, engine::PlanArm::right);
}

}  // namespace
}  // namespace bead::server
