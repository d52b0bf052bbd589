#include "server/json/trajectory_json.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

namespace bead::server {
namespace {

using engine::TimeMapKind;
using engine::TrajectoryKind;
using engine::TrajectorySpec;
using nlohmann::json;

TrajectorySpec spec_of(const std::string& text, const std::string& path = "") {
  auto r = trajectory_spec_from_json(json::parse(text), path);
  EXPECT_TRUE(r.ok()) << text << ": " << (r.ok() ? "" : r.error().message);
  return r.ok() ? *r : TrajectorySpec{};
}

engine::Error spec_error(const json& j, const std::string& path = "") {
  auto r = trajectory_spec_from_json(j, path);
  EXPECT_FALSE(r.ok()) << j.dump();
  return r.ok() ? engine::Error{} : r.error();
}

engine::Error spec_error(const std::string& text, const std::string& path = "") {
  return spec_error(json::parse(text), path);
}

engine::Error spec_error(const char* text, const std::string& path = "") {
  return spec_error(json::parse(text), path);
}

engine::Error build_error(const std::string& text, const std::string& path = "") {
  auto r = trajectory_from_json(json::parse(text), path);
  EXPECT_FALSE(r.ok()) << text;
  return r.ok() ? engine::Error{} : r.error();
}

// The message names the field it is about and contains `why`.
void expect_names(const engine::Error& e, const std::string& field, const std::string& why) {
  EXPECT_EQ(e.field, field) << e.message;
  EXPECT_NE(e.message.find(field), std::string::npos) << e.message;
  EXPECT_NE(e.message.find(why), std::string::npos)
      << "expected \"" << why << "\" in " << e.message;
}

json min_jerk(double x = 0.1, double start_s = -1.0) {
  json j = {{"kind", "min_jerk"}, {"from", {0, 0, 0}}, {"to", {x, 0, 0}}, {"duration_s", 1.0}};
  if (start_s >= 0.0) j["start_s"] = start_s;
  return j;
}

// A superposition of `components` (a JSON array, whatever it holds).
json superposition_of(json components) {
  json j = json::object();
  j["kind"] = "superposition";
  j["components"] = std::move(components);
  return j;
}

json superposition(const std::vector<json>& components) {
  json list = json::array();
  for (const json& c : components) list.push_back(c);
  return superposition_of(std::move(list));
}

const Eigen::Vector3d kZero = Eigen::Vector3d::Zero();

// ---- each kind parses ---------------------------------------------------------------------

TEST(TrajectoryJson, MinJerkParses) {
  const TrajectorySpec s = spec_of(
      R"({"kind": "min_jerk", "from": [0.1, -0.2, 0.03], "to": [0, 0.2, 0.05], "duration_s": 1.5})");
  EXPECT_EQ(s.kind, TrajectoryKind::min_jerk);
  EXPECT_EQ(s.from.p, Eigen::Vector3d(0.1, -0.2, 0.03));
  EXPECT_EQ(s.to.p, Eigen::Vector3d(0, 0.2, 0.05));
  EXPECT_EQ(s.from.v, kZero);
  EXPECT_EQ(s.to.a, kZero);
  EXPECT_EQ(s.duration_s, 1.5);
  EXPECT_EQ(s.time_map.kind, TimeMapKind::linear);
  EXPECT_EQ(s.start_s, 0.0);
  EXPECT_TRUE(s.components.empty());
  // Integers are numbers too.
  const TrajectorySpec ints =
      spec_of(R"({"kind": "min_jerk", "from": [0, 0, 0], "to": [1, 2, 3], "duration_s": 2})");
  EXPECT_EQ(ints.to.p, Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(ints.duration_s, 2.0);
}

TEST(TrajectoryJson, QuinticParsesBoundaryStatesWithOptionalRates) {
  const TrajectorySpec s = spec_of(R"({"kind": "quintic",
      "from": {"p": [0.1, 0, 0], "v": [0.2, -0.1, 0], "a": [0, 0, 1.5]},
      "to": {"p": [0, 0.1, 0.02]},
      "duration_s": 0.8})");
  EXPECT_EQ(s.kind, TrajectoryKind::quintic);
  EXPECT_EQ(s.from.p, Eigen::Vector3d(0.1, 0, 0));
  EXPECT_EQ(s.from.v, Eigen::Vector3d(0.2, -0.1, 0));
  EXPECT_EQ(s.from.a, Eigen::Vector3d(0, 0, 1.5));
  EXPECT_EQ(s.to.p, Eigen::Vector3d(0, 0.1, 0.02));
  EXPECT_EQ(s.to.v, kZero);
  EXPECT_EQ(s.to.a, kZero);
  EXPECT_EQ(s.duration_s, 0.8);

  const TrajectorySpec only_v = spec_of(
      R"({"kind": "quintic", "from": {"p": [0, 0, 0], "v": [1, 0, 0]}, "to": {"p": [0.1, 0, 0],
          "a": [0, 2, 0]}, "duration_s": 1})");
  EXPECT_EQ(only_v.from.v, Eigen::Vector3d(1, 0, 0));
  EXPECT_EQ(only_v.from.a, kZero);
  EXPECT_EQ(only_v.to.v, kZero);
  EXPECT_EQ(only_v.to.a, Eigen::Vector3d(0, 2, 0));
}

TEST(TrajectoryJson, Tau7ParsesTheMidVelocityRatio) {
  const TrajectorySpec s = spec_of(
      R"({"kind": "tau7", "from": [0, 0, 0], "to": [0.2, 0, 0], "duration_s": 1,
          "mid_velocity_ratio": 1.05})");
  EXPECT_EQ(s.kind, TrajectoryKind::tau7);
  EXPECT_EQ(s.mid_velocity_ratio, 1.05);
  const TrajectorySpec fallback =
      spec_of(R"({"kind": "tau7", "from": [0, 0, 0], "to": [0.2, 0, 0], "duration_s": 1})");
  EXPECT_EQ(fallback.mid_velocity_ratio, 15.0 / 16.0);
}

TEST(TrajectoryJson, UpAndOverParsesTheHeight) {
  const TrajectorySpec s = spec_of(
      R"({"kind": "up_and_over", "from": [0, 0, 0.01], "to": [0.2, 0, 0.01], "duration_s": 1.2,
          "height_m": 0.05})");
  EXPECT_EQ(s.kind, TrajectoryKind::up_and_over);
  EXPECT_EQ(s.height_m, 0.05);
  EXPECT_EQ(s.mid_velocity_ratio, 15.0 / 16.0);
  const TrajectorySpec r = spec_of(
      R"({"kind": "up_and_over", "from": [0, 0, 0], "to": [0.2, 0, 0], "duration_s": 1,
          "height_m": -0.02, "mid_velocity_ratio": 1})");
  EXPECT_EQ(r.height_m, -0.02);
  EXPECT_EQ(r.mid_velocity_ratio, 1.0);
}

TEST(TrajectoryJson, SuperpositionParsesComponentsAndStartTimes) {
  const TrajectorySpec s = spec_of(R"({"kind": "superposition", "components": [
      {"kind": "min_jerk", "from": [0, 0, 0], "to": [0.1, 0, 0], "duration_s": 1},
      {"kind": "up_and_over", "from": [0, 0, 0], "to": [0, 0.1, 0], "duration_s": 0.5,
       "height_m": 0.03, "start_s": 0.25},
      {"kind": "superposition", "start_s": 0.5, "components": [
        {"kind": "tau7", "from": [0, 0, 0], "to": [0, 0, 0.1], "duration_s": 0.3,
         "start_s": 0.1}]}]})");
  EXPECT_EQ(s.kind, TrajectoryKind::superposition);
  ASSERT_EQ(s.components.size(), 3u);
  EXPECT_EQ(s.components[0].kind, TrajectoryKind::min_jerk);
  EXPECT_EQ(s.components[0].start_s, 0.0);
  EXPECT_EQ(s.components[1].kind, TrajectoryKind::up_and_over);
  EXPECT_EQ(s.components[1].start_s, 0.25);
  EXPECT_EQ(s.components[1].height_m, 0.03);
  EXPECT_EQ(s.components[2].kind, TrajectoryKind::superposition);
  EXPECT_EQ(s.components[2].start_s, 0.5);
  ASSERT_EQ(s.components[2].components.size(), 1u);
  EXPECT_EQ(s.components[2].components[0].kind, TrajectoryKind::tau7);
  EXPECT_EQ(s.components[2].components[0].start_s, 0.1);
  EXPECT_EQ(s.components[2].components[0].to.p, Eigen::Vector3d(0, 0, 0.1));

  // And it builds: the sum ends where the components' displacements add up.
  auto t = trajectory_from_json(json::parse(R"({"kind": "superposition", "components": [
      {"kind": "min_jerk", "from": [0, 0, 0], "to": [0.1, 0, 0], "duration_s": 1},
      {"kind": "min_jerk", "from": [0, 0, 0], "to": [0, 0.1, 0], "duration_s": 1,
       "start_s": 0.5}]})"),
                                "");
  ASSERT_TRUE(t.ok()) << t.error().message;
  EXPECT_DOUBLE_EQ(t->duration_s(), 1.5);
  EXPECT_NEAR((t->end() - Eigen::Vector3d(0.1, 0.1, 0)).norm(), 0.0, 1e-15);
}

TEST(TrajectoryJson, TimeMapsParse) {
  const std::string base = R"({"kind": "min_jerk", "from": [0, 0, 0], "to": [0.1, 0, 0],
      "duration_s": 2, "time_map": )";
  const TrajectorySpec linear = spec_of(base + R"({"kind": "linear"}})");
  EXPECT_EQ(linear.time_map.kind, TimeMapKind::linear);
  const TrajectorySpec quadratic = spec_of(base + R"({"kind": "quadratic", "b_per_s": 1.5}})");
  EXPECT_EQ(quadratic.time_map.kind, TimeMapKind::quadratic);
  EXPECT_EQ(quadratic.time_map.b_per_s, 1.5);
  const TrajectorySpec progress = spec_of(base + R"({"kind": "progress"}})");
  EXPECT_EQ(progress.time_map.kind, TimeMapKind::progress);
  // The kind defaults to linear.
  EXPECT_EQ(spec_of(base + "{}}").time_map.kind, TimeMapKind::linear);

  EXPECT_EQ(time_map_to_json(quadratic.time_map), json::parse(R"({"kind": "quadratic",
      "b_per_s": 1.5})"));
  EXPECT_EQ(time_map_to_json(progress.time_map), json::parse(R"({"kind": "progress"})"));
  EXPECT_EQ(time_map_to_json(linear.time_map), json::parse(R"({"kind": "linear"})"));

  // The parsed map reaches the trajectory: quadratic b 0 starts at rest in tau.
  auto slow_start =
      trajectory_from_json(json::parse(base + R"({"kind": "quadratic", "b_per_s": 0}})"), "");
  ASSERT_TRUE(slow_start.ok()) << slow_start.error().message;
  auto fast_start =
      trajectory_from_json(json::parse(base + R"({"kind": "quadratic", "b_per_s": 2}})"), "");
  ASSERT_TRUE(fast_start.ok()) << fast_start.error().message;
  EXPECT_LT(slow_start->at(0.5).position.x(), fast_start->at(0.5).position.x());
}

// ---- rejections name the field and say why ------------------------------------------------

TEST(TrajectoryJson, KindMustBeKnown) {
  const auto unknown =
      spec_error(R"({"kind": "spline", "from": [0, 0, 0], "to": [0.1, 0, 0], "duration_s": 1})");
  expect_names(unknown, "kind", "must be one of");
  EXPECT_EQ(unknown.code, "invalid_field");
  EXPECT_NE(unknown.message.find("spline"), std::string::npos) << unknown.message;
  EXPECT_NE(unknown.message.find("up_and_over"), std::string::npos) << unknown.message;

  const auto missing = spec_error(R"({"from": [0, 0, 0], "to": [0.1, 0, 0], "duration_s": 1})");
  expect_names(missing, "kind", "is required");
  EXPECT_EQ(missing.code, "missing_field");

  expect_names(spec_error(R"({"kind": 3})"), "kind", "must be one of");
  expect_names(spec_error(R"({"kind": "spline"})", "spec"), "spec.kind", "must be one of");
}

TEST(TrajectoryJson, SpecMustBeAnObject) {
  expect_names(spec_error(R"([1, 2, 3])", "spec"), "spec", "must be a JSON object");
  expect_names(spec_error(R"("min_jerk")", "spec"), "spec", "must be a JSON object");
}

TEST(TrajectoryJson, UnknownFieldsAreRejectedPerKind) {
  json j = min_jerk();
  j["height_m"] = 0.05;
  auto e = spec_error(j);
  expect_names(e, "height_m", "is not a known field");
  EXPECT_EQ(e.code, "unknown_field");

  j = min_jerk();
  j["mid_velocity_ratio"] = 1.0;
  expect_names(spec_error(j), "mid_velocity_ratio", "is not a known field");

  j = min_jerk();
  j["speed"] = 1.0;
  expect_names(spec_error(j, "spec"), "spec.speed", "is not a known field");

  // tau7 knows the ratio but not the height.
  expect_names(spec_error(R"({"kind": "tau7", "from": [0, 0, 0], "to": [0.1, 0, 0],
      "duration_s": 1, "height_m": 0.1})"),
               "height_m", "is not a known field");
  expect_names(spec_error(R"({"kind": "quintic", "from": {"p": [0, 0, 0]},
      "to": {"p": [0.1, 0, 0]}, "duration_s": 1, "mid_velocity_ratio": 1})"),
               "mid_velocity_ratio", "is not a known field");
  // A superposition has no endpoints of its own.
  expect_names(spec_error(R"({"kind": "superposition", "duration_s": 1, "components": [
      {"kind": "min_jerk", "from": [0, 0, 0], "to": [0.1, 0, 0], "duration_s": 1}]})"),
               "duration_s", "is not a known field");
  // Unknown fields inside a quintic's boundary state.
  expect_names(spec_error(R"({"kind": "quintic", "from": {"p": [0, 0, 0], "j": [0, 0, 0]},
      "to": {"p": [0.1, 0, 0]}, "duration_s": 1})"),
               "from.j", "is not a known field");
}

TEST(TrajectoryJson, StartTimeIsOnlyForComponents) {
  json top = min_jerk();
  top["start_s"] = 0.5;
  auto e = spec_error(top);
  expect_names(e, "start_s", "is not a known field");
  EXPECT_EQ(e.code, "unknown_field");
  // Even a zero start time: the field itself is not known at the top.
  top["start_s"] = 0;
  expect_names(spec_error(top), "start_s", "is not a known field");
  expect_names(spec_error(top, "spec"), "spec.start_s", "is not a known field");

  json sup = superposition({min_jerk()});
  sup["start_s"] = 0.5;
  expect_names(spec_error(sup), "start_s", "is not a known field");
  EXPECT_FALSE(trajectory_from_json(sup, "").ok());
}

TEST(TrajectoryJson, TimeMapFieldsArePerKind) {
  json j = min_jerk();
  j["time_map"] = {{"kind", "linear"}, {"b_per_s", 1.0}};
  auto e = spec_error(j);
  expect_names(e, "time_map.b_per_s", "is not a known field");
  EXPECT_EQ(e.code, "unknown_field");

  j["time_map"] = {{"kind", "progress"}, {"b_per_s", 1.0}};
  expect_names(spec_error(j), "time_map.b_per_s", "is not a known field");

  j["time_map"] = {{"b_per_s", 1.0}};  // linear by default
  expect_names(spec_error(j), "time_map.b_per_s", "is not a known field");

  j["time_map"] = {{"kind", "cubic"}};
  expect_names(spec_error(j), "time_map.kind", "must be one of");

  j["time_map"] = {{"kind", "quadratic"}};
  auto missing = spec_error(j);
  expect_names(missing, "time_map.b_per_s", "is required");
  EXPECT_EQ(missing.code, "missing_field");

  j["time_map"] = {{"kind", "quadratic"}, {"b_per_s", "fast"}};
  expect_names(spec_error(j), "time_map.b_per_s", "must be a finite number");

  j["time_map"] = "linear";
  expect_names(spec_error(j), "time_map", "must be a JSON object");
}

TEST(TrajectoryJson, PointsMustBeThreeNumbers) {
  json j = min_jerk();
  j["from"] = {0, 0};
  auto e = spec_error(j);
  expect_names(e, "from", "three numbers");
  EXPECT_EQ(e.code, "invalid_field");

  j = min_jerk();
  j["from"] = {0, 0, 0, 0};
  expect_names(spec_error(j), "from", "three numbers");

  j = min_jerk();
  j["to"] = {0, "a", 0};
  expect_names(spec_error(j), "to", "three numbers");

  j = min_jerk();
  j["to"] = {0, true, 0};
  expect_names(spec_error(j, "spec"), "spec.to", "three numbers");

  j = min_jerk();
  j["to"] = {{"p", {0.1, 0, 0}}};  // a boundary state is for a quintic
  expect_names(spec_error(j), "to", "three numbers");

  j = min_jerk();
  j.erase("from");
  auto missing = spec_error(j);
  expect_names(missing, "from", "is required");
  EXPECT_EQ(missing.code, "missing_field");
}

TEST(TrajectoryJson, DurationIsRequiredAndANumber) {
  json j = min_jerk();
  j.erase("duration_s");
  auto e = spec_error(j);
  expect_names(e, "duration_s", "is required");
  EXPECT_EQ(e.code, "missing_field");

  j["duration_s"] = "1";
  expect_names(spec_error(j), "duration_s", "must be a finite number");
  j["duration_s"] = nullptr;  // null is absent
  expect_names(spec_error(j), "duration_s", "is required");

  // The range is the build's.
  j["duration_s"] = -1;
  auto built = trajectory_from_json(j, "spec");
  ASSERT_FALSE(built.ok());
  expect_names(built.error(), "spec.duration_s", "greater than 0");
}

TEST(TrajectoryJson, QuinticBoundaryStatesNameTheirFields) {
  const std::string to = R"("to": {"p": [0.1, 0, 0]}, "duration_s": 1})";
  expect_names(spec_error(R"({"kind": "quintic", "from": {"p": [0, 0, 0], "v": [0, 0]}, )" + to),
               "from.v", "three numbers");
  expect_names(
      spec_error(R"({"kind": "quintic", "from": {"p": [0, 0, 0], "a": [0, "x", 0]}, )" + to),
      "from.a", "three numbers");
  expect_names(spec_error(R"({"kind": "quintic", "from": {"v": [0, 0, 0]}, )" + to), "from.p",
               "is required");
  expect_names(spec_error(R"({"kind": "quintic", "from": [0, 0, 0], )" + to), "from",
               "must be a JSON object");
  expect_names(spec_error(R"({"kind": "quintic", "from": {"p": [0, 0, 0]}, "duration_s": 1})"),
               "to", "is required");
  expect_names(spec_error(R"({"kind": "superposition", "components": [{"kind": "quintic",
      "from": {"p": [0, 0, 0], "v": [0, 0, 0, 0]}, )" +
                              to + "]}",
                          "spec"),
               "spec.components[0].from.v", "three numbers");
}

TEST(TrajectoryJson, NestedErrorsNameTheFullPath) {
  json bad = min_jerk();
  bad["time_map"] = {{"kind", "linear"}, {"b_per_s", 1.0}};
  const json sup = superposition({min_jerk(), bad});
  expect_names(spec_error(sup), "components[1].time_map.b_per_s", "is not a known field");
  expect_names(spec_error(sup, "spec"), "spec.components[1].time_map.b_per_s",
               "is not a known field");

  json missing = min_jerk();
  missing.erase("duration_s");
  expect_names(spec_error(superposition({min_jerk(), superposition({min_jerk(), missing})})),
               "components[1].components[1].duration_s", "is required");

  json b_missing = min_jerk();
  b_missing["time_map"] = {{"kind", "quadratic"}};
  expect_names(spec_error(superposition({min_jerk(), b_missing}), "spec"),
               "spec.components[1].time_map.b_per_s", "is required");

  // Build errors carry the same paths.
  json b_out = min_jerk();
  b_out["time_map"] = {{"kind", "quadratic"}, {"b_per_s", 9}};
  auto built = trajectory_from_json(superposition({min_jerk(), b_out}), "spec");
  ASSERT_FALSE(built.ok());
  expect_names(built.error(), "spec.components[1].time_map.b_per_s", "is outside [0, 4]");

  // A component may give start_s (0 included); a negative one is out of range.
  auto zero_start = trajectory_from_json(superposition({min_jerk(), min_jerk(0.1, 0.0)}), "");
  ASSERT_TRUE(zero_start.ok()) << zero_start.error().message;
  json late = superposition({min_jerk(), min_jerk()});
  late["components"][1]["start_s"] = -0.5;
  auto before_zero = trajectory_from_json(late, "");
  ASSERT_FALSE(before_zero.ok());
  expect_names(before_zero.error(), "components[1].start_s", "is outside");
}

TEST(TrajectoryJson, SuperpositionNeedsOneTo32Components) {
  auto none = spec_error(superposition_of(json::array()));
  expect_names(none, "components", "1 to 32");
  EXPECT_NE(none.message.find("got 0"), std::string::npos) << none.message;

  auto absent = spec_error(R"({"kind": "superposition"})");
  expect_names(absent, "components", "is required");

  expect_names(spec_error(R"({"kind": "superposition", "components": {}})"), "components",
               "must be an array");

  json many = json::array();
  for (int i = 0; i < 33; ++i) many.push_back(min_jerk());
  auto too_many = spec_error(superposition_of(many), "spec");
  expect_names(too_many, "spec.components", "1 to 32");
  EXPECT_NE(too_many.message.find("got 33"), std::string::npos) << too_many.message;

  many.erase(many.size() - 1);
  ASSERT_EQ(many.size(), 32u);
  auto at_limit = trajectory_from_json(superposition_of(many), "");
  ASSERT_TRUE(at_limit.ok()) << at_limit.error().message;
  EXPECT_NEAR(at_limit->end().x(), 3.2, 1e-12);

  // A component that is not an object.
  expect_names(spec_error(superposition({min_jerk(), 7})), "components[1]",
               "must be a JSON object");
}

TEST(TrajectoryJson, SuperpositionsNestAtMostFourDeep) {
  // depth superpositions, one inside the other, around one movement.
  auto nested = [](int depth) {
    json j = min_jerk();
    for (int i = 0; i < depth; ++i) j = superposition({j});
    return j;
  };
  for (int depth = 1; depth <= 4; ++depth) {
    auto t = trajectory_from_json(nested(depth), "spec");
    EXPECT_TRUE(t.ok()) << depth << " deep: " << (t.ok() ? "" : t.error().message);
  }
  const auto e = spec_error(nested(5), "spec");
  EXPECT_EQ(e.field, "spec.components[0].components[0].components[0].components[0]") << e.message;
  EXPECT_NE(e.message.find("4"), std::string::npos) << e.message;
  EXPECT_NE(e.message.find("deep"), std::string::npos) << e.message;
  EXPECT_FALSE(trajectory_from_json(nested(6), "").ok());
}

TEST(TrajectoryJson, QuadraticOutOfRangeGivesTheExactMessage) {
  const std::string text = R"({"kind": "min_jerk", "from": [0, 0, 0], "to": [0.1, 0, 0],
      "duration_s": 2, "time_map": {"kind": "quadratic", "b_per_s": 5}})";
  // The parse alone accepts it: the range is the build's.
  spec_of(text);
  const auto e = build_error(text);
  EXPECT_EQ(e.field, "time_map.b_per_s");
  EXPECT_EQ(e.code, "invalid_field");
  EXPECT_EQ(e.message,
            "time_map.b_per_s: 5 is outside [0, 2] for duration_s 2 (tau must be monotonic)");
  const auto under_spec = build_error(text, "spec");
  EXPECT_EQ(under_spec.field, "spec.time_map.b_per_s");
  EXPECT_EQ(under_spec.message,
            "spec.time_map.b_per_s: 5 is outside [0, 2] for duration_s 2 (tau must be monotonic)");
}

// ---- preview ------------------------------------------------------------------------------

TEST(TrajectoryPreviewJson, MinJerkSummaryAndSamples) {
  const Eigen::Vector3d from(0.05, -0.1, 0.02);
  const Eigen::Vector3d to(-0.12, 0.15, 0.1);
  const double T = 1.5;
  json spec = {{"kind", "min_jerk"},
               {"from", {from.x(), from.y(), from.z()}},
               {"to", {to.x(), to.y(), to.z()}},
               {"duration_s", T}};
  auto trajectory = trajectory_from_json(spec, "spec");
  ASSERT_TRUE(trajectory.ok()) << trajectory.error().message;
  auto times = engine::SampleTimes::make(T, 100.0, "rate_hz");
  ASSERT_TRUE(times.ok());
  // Through text, as a client gets it.
  const json p = json::parse(trajectory_preview_json(*trajectory, *times).dump());

  for (const char* key : {"duration_s", "jerk_cost", "path_length_m", "samples", "t", "position",
                          "velocity", "acceleration", "speed"}) {
    EXPECT_TRUE(p.contains(key)) << key;
  }
  const double D = (to - from).norm();
  EXPECT_EQ(p["duration_s"].get<double>(), T);
  const double cost = 720.0 * D * D / std::pow(T, 5);
  EXPECT_NEAR(p["jerk_cost"].get<double>(), cost, 1e-9 * cost);
  EXPECT_NEAR(p["path_length_m"].get<double>(), D, 1e-10 * D);
  ASSERT_TRUE(p["samples"].is_number_integer());
  EXPECT_EQ(p["samples"].get<std::size_t>(), 151u);

  for (const char* key : {"t", "position", "velocity", "acceleration", "speed"}) {
    ASSERT_TRUE(p[key].is_array()) << key;
    EXPECT_EQ(p[key].size(), 151u) << key;
  }
  auto point = [](const json& a) {
    EXPECT_TRUE(a.is_array() && a.size() == 3) << a.dump();
    return Eigen::Vector3d(a[0].get<double>(), a[1].get<double>(), a[2].get<double>());
  };
  EXPECT_EQ(point(p["position"].front()), from);
  EXPECT_EQ(point(p["position"].back()), to);
  EXPECT_EQ(point(p["velocity"].front()), kZero);
  EXPECT_EQ(point(p["velocity"].back()), kZero);
  EXPECT_EQ(p["t"].front().get<double>(), 0.0);
  EXPECT_EQ(p["t"].back().get<double>(), T);
  EXPECT_EQ(point(p["start"]), from);
  EXPECT_EQ(point(p["end"]), to);

  double peak = 0.0;
  for (std::size_t i = 0; i < 151; ++i) {
    const double t = p["t"][i].get<double>();
    EXPECT_EQ(t, (*times)[i]) << "i " << i;
    const engine::TrajectoryPoint q = trajectory->at(t);
    EXPECT_EQ(point(p["position"][i]), q.position) << "i " << i;
    EXPECT_EQ(point(p["velocity"][i]), q.velocity) << "i " << i;
    EXPECT_EQ(point(p["acceleration"][i]), q.acceleration) << "i " << i;
    EXPECT_EQ(p["speed"][i].get<double>(), q.velocity.norm()) << "i " << i;
    peak = std::max(peak, p["speed"][i].get<double>());
  }
  // 1.5 s at 100 Hz puts sample 75 at the middle, where the speed peaks at 1.875 D / T.
  EXPECT_NEAR((point(p["position"][75]) - 0.5 * (from + to)).norm(), 0.0, 1e-15);
  EXPECT_NEAR(peak, 1.875 * D / T, 1e-12);
}

TEST(TrajectoryPreviewJson, EndOffTheGridIsTheLastSample) {
  auto trajectory = trajectory_from_json(
      json::parse(R"({"kind": "up_and_over", "from": [0, 0, 0], "to": [0.2, 0, 0],
                      "duration_s": 1.05, "height_m": 0.04})"),
      "");
  ASSERT_TRUE(trajectory.ok()) << trajectory.error().message;
  auto times = engine::SampleTimes::make(1.05, 10.0, "rate_hz");
  ASSERT_TRUE(times.ok());
  const json p = trajectory_preview_json(*trajectory, *times);
  EXPECT_EQ(p["samples"].get<std::size_t>(), 12u);
  ASSERT_EQ(p["t"].size(), 12u);
  EXPECT_EQ(p["t"][11].get<double>(), 1.05);
  EXPECT_EQ(p["position"][11], json::parse("[0.2, 0, 0]"));
  EXPECT_EQ(p["speed"][11].get<double>(), 0.0);
  EXPECT_GT(p["path_length_m"].get<double>(), 0.2);  // over, not straight across
}

}  // namespace
}  // namespace bead::server
