#include "server/api/plan_preview.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "engine/therapy/movement_schedule.hpp"
#include "server/json/plan_json.hpp"

namespace bead::server {
namespace {

using nlohmann::json;

json fixture(const std::string& name) {
  std::ifstream in(std::string(BEAD_FIXTURES) + "/" + name);
  std::ostringstream text;
  text << in.rdbuf();
  return json::parse(text.str());
}

json preview(const json& body) {
  auto r = plan_preview(body, engine::RobotConfig{});
  EXPECT_TRUE(r.ok()) << (r.ok() ? "" : r.error().field + ": " + r.error().message);
  return r.ok() ? *r : json();
}

engine::Error preview_error(const json& body) {
  auto r = plan_preview(body, engine::RobotConfig{});
  EXPECT_FALSE(r.ok()) << body.dump();
  return r.ok() ? engine::Error{} : r.error();
}

double distance(const json& a, const json& b) {
  return std::hypot(a[0].get<double>() - b[0].get<double>(),
                    a[1].get<double>() - b[1].get<double>(),
                    a[2].get<double>() - b[2].get<double>());
}

TEST(PlanPreview, TheDemoPlanAsItsMovementsWithSampledPaths) {
  const json p = preview({{"plan", demo_plan_json()}});
  auto plan = plan_from_json(demo_plan_json(), "plan", engine::RobotConfig{});
  ASSERT_TRUE(plan.ok());
  EXPECT_EQ(p["plan"], plan_to_json(*plan));  // the normal form
  EXPECT_DOUBLE_EQ(p["duration_s"].get<double>(), 16.0);
  EXPECT_EQ(p["trials_total"], 8);
  EXPECT_EQ(p["home"], json::array({0.0, 0.0, 0.0}));
  const json& w = p["workspace"];
  EXPECT_DOUBLE_EQ(w["axis_x_m"].get<double>(), 0.46);
  EXPECT_DOUBLE_EQ(w["r_min_m"].get<double>(), 0.28);
  EXPECT_DOUBLE_EQ(w["r_max_m"].get<double>(), 0.64);
  EXPECT_DOUBLE_EQ(w["rotation_rad"].get<double>(), 0.5);
  EXPECT_DOUBLE_EQ(w["z_min_m"].get<double>(), -0.2);
  EXPECT_DOUBLE_EQ(w["z_max_m"].get<double>(), 0.2);
  EXPECT_DOUBLE_EQ(w["wall_m"].get<double>(), 0.01);

  ASSERT_EQ(p["movements"].size(), 8u);
  const auto schedule = engine::MovementSchedule::from_plan(*plan);
  for (std::size_t i = 0; i < 8; ++i) {
    const json& m = p["movements"][i];
    // The fields of a session's movement list, and the path sampled at 50 Hz plus the end.
    EXPECT_EQ(m["index"], i);
    EXPECT_EQ(m["exercise"], 0);
    EXPECT_EQ(m["kind"], "point_to_point");
    EXPECT_EQ(m["mode"], "passive");
    EXPECT_EQ(m["is_return"], i % 2 == 1);
    EXPECT_DOUBLE_EQ(m["start_s"].get<double>(), schedule.movements[i].start_s);
    EXPECT_DOUBLE_EQ(m["duration_s"].get<double>(), 1.5);
    EXPECT_EQ(m["targets"], json::array({m["to"]}));
    const json& path = m["path"];
    ASSERT_EQ(path["t"].size(), 76u);  // 0, 0.02, ..., 1.5
    ASSERT_EQ(path["position"].size(), 76u);
    ASSERT_EQ(path["speed"].size(), 76u);
    EXPECT_EQ(path["t"][0], 0.0);
    EXPECT_DOUBLE_EQ(path["t"][75].get<double>(), 1.5);
    EXPECT_NEAR(path["t"][1].get<double>(), 0.02, 1e-15);
    EXPECT_LT(distance(path["position"][0], m["from"]), 1e-12);
    EXPECT_LT(distance(path["position"][75], m["to"]), 1e-12);
    EXPECT_EQ(path["speed"][0], 0.0);
    // Minimum jerk: the peak speed 1.875 D / T at mid-movement.
    const double d = distance(m["from"], m["to"]);
    double peak = 0.0;
    for (const json& v : path["speed"]) peak = std::max(peak, v.get<double>());
    EXPECT_LE(peak, 1.875 * d / 1.5 + 1e-12);
    EXPECT_GT(peak, 0.99 * 1.875 * d / 1.5);
    for (const char* only : {"offered_paths", "ball", "intercept_s", "height_m"})
      EXPECT_FALSE(m.contains(only)) << only;
  }
}

TEST(PlanPreview, EveryKindShowsWhatItOffers) {
  const json p = preview({{"plan", fixture("every_kind_plan.json")}, {"rate_hz", 20}});
  bool fork = false, ball = false, over = false;
  for (const json& m : p["movements"]) {
    const std::string kind = m["kind"];
    if (kind == "fork") {
      fork = true;
      ASSERT_TRUE(m.contains("offered_paths"));
      ASSERT_EQ(m["offered_paths"].size(), 3u);
      ASSERT_EQ(m["targets"].size(), 3u);
      for (std::size_t i = 0; i < 3; ++i) {
        const json& offered = m["offered_paths"][i];
        EXPECT_EQ(offered["target"], i);
        EXPECT_FALSE(offered.contains("t"));  // the movement's path's times
        ASSERT_EQ(offered["position"].size(), m["path"]["t"].size());
        EXPECT_EQ(offered["speed"].size(), m["path"]["t"].size());
        EXPECT_LT(distance(offered["position"].back(), m["targets"][i]), 1e-12);
      }
      EXPECT_EQ(m["offered_paths"][0]["position"], m["path"]["position"]);
    } else {
      EXPECT_FALSE(m.contains("offered_paths"));
    }
    if (kind == "intercept") {
      ball = true;
      const json& b = m["ball"];
      // The ball's flight over its 1.5 s window at 20 Hz, from its launch.
      ASSERT_EQ(b["t"].size(), 31u);
      ASSERT_EQ(b["position"].size(), 31u);
      EXPECT_EQ(b["position"][0], json::array({0.05, 0.35, -1.0}));
      const double ti = m["intercept_s"].get<double>();
      EXPECT_GT(ti, 0.3);
      EXPECT_LE(ti, 1.5);
      EXPECT_NEAR(m["duration_s"].get<double>(), ti, 1e-12);  // the reach meets the ball
      EXPECT_NEAR(m["path"]["t"].back().get<double>(), ti, 1e-12);
    } else {
      EXPECT_FALSE(m.contains("ball"));
      EXPECT_FALSE(m.contains("intercept_s"));
    }
    if (kind == "up_and_over") {
      over = true;
      EXPECT_DOUBLE_EQ(m["height_m"].get<double>(), 0.08);
      // It lifts over the obstacle on the way (and on the way back).
      double top = -1.0;
      for (const json& q : m["path"]["position"]) top = std::max(top, q[2].get<double>());
      EXPECT_GT(top, 0.07);
    } else {
      EXPECT_FALSE(m.contains("height_m"));
    }
  }
  EXPECT_TRUE(fork && ball && over);
}

TEST(PlanPreview, ThePlanIsCheckedAsASessionsIs) {
  EXPECT_EQ(preview_error(json::object()).field, "plan");
  EXPECT_EQ(preview_error(json::object()).code, "missing_field");
  EXPECT_EQ(preview_error({{"plan", {{"exercises", json::array()}}}}).field, "plan.exercises");
  // A target outside the workspace.
  const json outside = json::parse(
      R"({"exercises": [{"kind": "point_to_point", "targets": [[0.1, 0, 0], [0.5, 0, 0]]}]})");
  const auto e = preview_error({{"plan", outside}});
  EXPECT_EQ(e.field, "plan.exercises[0].targets[1]");
  EXPECT_EQ(e.code, "invalid_field");
  // The same error as POST /api/sessions gives.
  auto direct = plan_from_json(outside, "plan", engine::RobotConfig{});
  ASSERT_FALSE(direct.ok());
  EXPECT_EQ(direct.error().field, e.field);
  EXPECT_EQ(direct.error().message, e.message);
  const auto unknown = preview_error({{"plan", demo_plan_json()}, {"spec", 1}});
  EXPECT_EQ(unknown.field, "spec");
  EXPECT_EQ(unknown.code, "unknown_field");
}

TEST(PlanPreview, TheRateIsOneTo200AndTheSamplesAreCapped) {
  for (const json& bad : {json(0), json(201), json("50"), json(-1)}) {
    const auto e = preview_error({{"plan", demo_plan_json()}, {"rate_hz", bad}});
    EXPECT_EQ(e.field, "rate_hz") << bad;
  }
  EXPECT_EQ(preview({{"plan", demo_plan_json()}, {"rate_hz", 1}})["movements"][0]["path"]["t"],
            json::array({0.0, 1.0, 1.5}));
  auto plan = plan_from_json(demo_plan_json(), "plan", engine::RobotConfig{});
  ASSERT_TRUE(plan.ok());
  // 8 movements of 76 samples at 50 Hz: 608.
  EXPECT_TRUE(plan_preview_json(*plan, engine::RobotConfig{}, 50.0, 608).ok());
  auto capped = plan_preview_json(*plan, engine::RobotConfig{}, 50.0, 607);
  ASSERT_FALSE(capped.ok());
  EXPECT_EQ(capped.error().field, "rate_hz");
  EXPECT_NE(capped.error().message.find("lower rate_hz"), std::string::npos);
  EXPECT_NE(capped.error().message.find("608"), std::string::npos);
}

TEST(PlanPreview, PathSamplesCanBeShiftedInTime) {
  const auto path = engine::Trajectory::min_jerk({0, 0, 0}, {0.1, 0, 0}, 1.0);
  const auto times = engine::SampleTimes::make(1.0, 4.0, "rate_hz");
  ASSERT_TRUE(times.ok());
  const json j = path_samples_json(path, *times, 10.0);
  EXPECT_EQ(j["t"], json::array({10.0, 10.25, 10.5, 10.75, 11.0}));
  EXPECT_EQ(j["position"][4], json::array({0.1, 0.0, 0.0}));
  EXPECT_NEAR(j["speed"][2].get<double>(), 1.875 * 0.1, 1e-12);
}

}  // namespace
}  // namespace bead::server
