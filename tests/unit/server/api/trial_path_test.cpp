#include "server/api/trial_path.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "demo_plan.hpp"

namespace bead::server {
namespace {

using nlohmann::json;

// The demo plan's first movement: 0 -> (0.12, 0, 0) in 1.5 s, after 0.5 s of rest.
const engine::MovementSchedule& schedule() {
  static const engine::MovementSchedule s =
      engine::MovementSchedule::from_plan(bead::testing::demo_plan());
  return s;
}

engine::TrialRecord first_trial() {
  engine::TrialRecord t;
  t.index = 0;
  t.start_s = 0.5;
  t.end_s = 2.2;
  t.target = Eigen::Vector3d(0.12, 0, 0);
  return t;
}

// A session's samples at 1 kHz: resting before the trial, then trial 0 with the hand 0.1 s
// behind the bead on the planned path (or at rest when `moves` is false), then trial 1.
std::vector<engine::Sample> session_samples(bool moves = true) {
  const engine::Trajectory& path = schedule().movements[0].path;
  std::vector<engine::Sample> out;
  for (int k = 0; k <= 3000; ++k) {
    engine::Sample s;
    s.t_s = k * 0.001;
    s.trial_index = s.t_s < 0.5 - 1e-9 ? -1 : s.t_s <= 2.2 + 1e-9 ? 0 : 1;
    const engine::TrajectoryPoint hand = path.at(s.t_s - 0.6);
    s.hand_position = moves ? hand.position : Eigen::Vector3d::Zero();
    s.hand_velocity = moves ? hand.velocity : Eigen::Vector3d::Zero();
    s.bead_position = path.at(s.t_s - 0.5).position;
    s.interaction_force = Eigen::Vector3d(3, 4, 0);
    out.push_back(s);
  }
  return out;
}

std::vector<db::EventRow> events() {
  std::vector<db::EventRow> out;
  for (double t : {0.3, 1.0, 2.2, 2.5}) {
    db::EventRow e;
    e.t_s = t;
    e.kind = engine::SessionEventKind::force_clamped;
    e.value = t;
    e.created_at = "2026-12-14T19:30:00Z";
    out.push_back(e);
  }
  return out;
}

json path_of(const engine::TrialRecord& trial, double rate_hz, bool moves = true) {
  TrialPathBuilder builder(schedule(), trial, rate_hz);
  for (const auto& s : session_samples(moves)) builder.add(s);
  return builder.finish(7, events());
}

double distance(const json& a, const Eigen::Vector3d& b) {
  return std::hypot(a[0].get<double>() - b.x(), a[1].get<double>() - b.y(),
                    a[2].get<double>() - b.z());
}

TEST(TrialPath, TheTrialsSamplesDecimatedWithItsPlannedPath) {
  const json p = path_of(first_trial(), 100.0);
  EXPECT_EQ(p["session_id"], 7);
  EXPECT_EQ(p["trial_index"], 0);
  EXPECT_EQ(p["start_s"], 0.5);
  EXPECT_EQ(p["end_s"], 2.2);
  // Every 10th sample of 1 kHz from the first, to the last: 0.5, 0.51, ..., 2.2.
  ASSERT_EQ(p["t"].size(), 171u);
  for (const char* name : {"position", "speed", "bead", "force_n"})
    EXPECT_EQ(p[name].size(), 171u) << name;
  EXPECT_DOUBLE_EQ(p["t"][0].get<double>(), 0.5);
  EXPECT_DOUBLE_EQ(p["t"][1].get<double>(), 0.51);
  EXPECT_DOUBLE_EQ(p["t"].back().get<double>(), 2.2);
  const engine::Trajectory& path = schedule().movements[0].path;
  const double t50 = p["t"][50].get<double>();
  EXPECT_LT(distance(p["position"][50], path.at(t50 - 0.6).position), 1e-12);
  EXPECT_LT(distance(p["bead"][50], path.at(t50 - 0.5).position), 1e-12);
  EXPECT_NEAR(p["speed"][50].get<double>(), path.at(t50 - 0.6).velocity.norm(), 1e-12);
  EXPECT_DOUBLE_EQ(p["force_n"][50].get<double>(), 5.0);

  // The planned path from the trial's start: 1.5 s at 100 Hz.
  const json& planned = p["planned"];
  ASSERT_EQ(planned["t"].size(), 151u);
  EXPECT_DOUBLE_EQ(planned["t"][0].get<double>(), 0.5);
  EXPECT_DOUBLE_EQ(planned["t"].back().get<double>(), 2.0);
  EXPECT_LT(distance(planned["position"][0], Eigen::Vector3d::Zero()), 1e-12);
  EXPECT_LT(distance(planned["position"].back(), Eigen::Vector3d(0.12, 0, 0)), 1e-12);
  EXPECT_EQ(planned["speed"].size(), 151u);

  // Events within [start_s, end_s].
  ASSERT_EQ(p["events"].size(), 2u);
  EXPECT_EQ(p["events"][0]["t_s"], 1.0);
  EXPECT_EQ(p["events"][1]["t_s"], 2.2);
  EXPECT_EQ(p["events"][0]["kind"], "force_clamped");
}

TEST(TrialPath, TheFitIsTheModelOfTheTrialsAnalysis) {
  const json p = path_of(first_trial(), 100.0);
  const json& fit = p["fit"];
  ASSERT_TRUE(fit.is_object()) << fit.dump();
  // The same fit as the trial's metrics (engine::TrialAnalyzer on the same samples).
  engine::TrialAnalyzer analyzer(schedule());
  for (const auto& s : session_samples()) analyzer.add(s);
  const auto metrics = analyzer.analyze(first_trial());
  ASSERT_TRUE(metrics.movement.ok());
  EXPECT_EQ(fit["onset_s"], metrics.movement->onset_s);
  EXPECT_EQ(fit["pmv_s"], metrics.movement->pmv.time_s);
  EXPECT_EQ(fit["residual_area_m2"], metrics.movement->min_jerk_fit.residual_area_m2);
  EXPECT_EQ(fit["adequate"], true);
  // A one-peaked reach: onset after the hand's 0.1 s delay, PMV near its end.
  EXPECT_GT(fit["onset_s"].get<double>(), 0.6);
  EXPECT_LT(fit["pmv_s"].get<double>(), 2.1 + 1e-9);
  // Sampled from the onset to the PMV, in session time, close to the hand.
  ASSERT_GE(fit["t"].size(), 2u);
  EXPECT_EQ(fit["t"].size(), fit["position"].size());
  EXPECT_EQ(fit["t"].size(), fit["speed"].size());
  EXPECT_DOUBLE_EQ(fit["t"][0].get<double>(), fit["onset_s"].get<double>());
  EXPECT_NEAR(fit["t"].back().get<double>(), fit["pmv_s"].get<double>(), 1e-9);
  const engine::Trajectory& path = schedule().movements[0].path;
  for (std::size_t i = 0; i < fit["t"].size(); ++i) {
    const double t = fit["t"][i].get<double>();
    EXPECT_LT(distance(fit["position"][i], path.at(t - 0.6).position), 1e-3) << "t = " << t;
  }
}

TEST(TrialPath, ATrialThatDidNotMoveHasNoFit) {
  const json p = path_of(first_trial(), 100.0, false);
  EXPECT_TRUE(p["fit"].is_null());
  EXPECT_EQ(p["t"].size(), 171u);
  EXPECT_TRUE(p["planned"].is_object());
}

TEST(TrialPath, OtherRatesTakeEveryKthSampleAndTheLast) {
  // 1000 / 300 rounds to every 3rd sample: 0, 3, ..., 1698, and the last (1700).
  const json p = path_of(first_trial(), 300.0);
  ASSERT_EQ(p["t"].size(), 568u);
  EXPECT_DOUBLE_EQ(p["t"][1].get<double>(), 0.503);
  EXPECT_DOUBLE_EQ(p["t"][566].get<double>(), 2.198);
  EXPECT_DOUBLE_EQ(p["t"][567].get<double>(), 2.2);
  // Above the recording's rate: every sample.
  EXPECT_EQ(path_of(first_trial(), 1000.0)["t"].size(), 1701u);
  EXPECT_EQ(path_of(first_trial(), 5000.0)["t"].size(), 1701u);
}

TEST(TrialPath, ATrialBeyondThePlanHasNoPlannedPath) {
  engine::TrialRecord t = first_trial();
  t.index = 1;  // the samples after 2.2 s
  t.start_s = 2.2;
  t.end_s = 3.0;
  const engine::MovementSchedule none;
  TrialPathBuilder builder(none, t, 100.0);
  for (const auto& s : session_samples()) builder.add(s);
  const json p = builder.finish(7, {});
  EXPECT_TRUE(p["planned"].is_null());
  EXPECT_EQ(p["t"].size(), 81u);
  EXPECT_TRUE(p["events"].empty());
}

TEST(TrialPath, TheRateQueryIsOneTo1000) {
  RouteParams params;
  EXPECT_EQ(*trial_path_rate_from_query(params), 100.0);
  params.query["rate_hz"] = "250.5";
  EXPECT_EQ(*trial_path_rate_from_query(params), 250.5);
  for (const char* bad : {"0", "1001", "abc", "", "10x", "nan", "-5"}) {
    params.query["rate_hz"] = bad;
    auto r = trial_path_rate_from_query(params);
    ASSERT_FALSE(r.ok()) << bad;
    EXPECT_EQ(r.error().field, "rate_hz");
    EXPECT_EQ(r.error().code, "invalid_field");
  }
}

}  // namespace
}  // namespace bead::server
