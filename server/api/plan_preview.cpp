#include "server/api/plan_preview.hpp"

#include <string>

#include "engine/control/workspace_wall.hpp"
#include "engine/therapy/intercept_plan.hpp"
#include "engine/therapy/movement_schedule.hpp"
#include "server/json/json_reader.hpp"
#include "server/json/plan_json.hpp"

namespace bead::server {
namespace {

using engine::Error;
using engine::Result;
using nlohmann::json;

// The sample times of a span of `duration_s`; every span of a checked plan is short enough.
engine::SampleTimes times_for(double duration_s, double rate_hz) {
  auto times = engine::SampleTimes::make(duration_s, rate_hz, "rate_hz");
  return times ? *times : *engine::SampleTimes::make(0.0, 1.0, "rate_hz");
}

std::size_t sample_count(double duration_s, double rate_hz) {
  return times_for(duration_s, rate_hz).size();
}

// Every sample the preview of `schedule` holds: each path, each path a fork offers, each ball.
std::size_t preview_samples(const engine::MovementSchedule& schedule, double rate_hz) {
  std::size_t n = 0;
  for (const engine::Movement& m : schedule.movements) {
    n += sample_count(m.path.duration_s(), rate_hz);
    for (const auto& offered : m.offered_paths) n += sample_count(offered.duration_s(), rate_hz);
    if (m.has_ball) n += sample_count(m.ball_window_s, rate_hz);
  }
  return n;
}

json workspace_json(const engine::RobotConfig& robot) {
  return {{"axis_x_m", robot.radial_centre_m()},
          {"r_min_m", robot.radial_min_m},
          {"r_max_m", robot.radial_max_m},
          {"rotation_rad", robot.base_rotation_limit_rad},
          {"z_min_m", -robot.vertical_travel_m},
          {"z_max_m", robot.vertical_travel_m},
          {"wall_m", engine::WorkspaceWallConfig{}.margin_m}};
}

json movement_preview_json(const engine::Plan& plan, const engine::Movement& m, double rate_hz) {
  json j = movement_to_json(m);
  j["path"] = path_samples_json(m.path, times_for(m.path.duration_s(), rate_hz));
  if (!m.offered_paths.empty()) {
    json offered = json::array();
    for (std::size_t i = 0; i < m.offered_paths.size(); ++i) {
      json one = path_samples_json(m.offered_paths[i],
                                   times_for(m.offered_paths[i].duration_s(), rate_hz));
      one.erase("t");  // the same times as the movement's path
      one["target"] = i;
      offered.push_back(std::move(one));
    }
    j["offered_paths"] = std::move(offered);
  }
  if (m.has_ball) {
    const engine::SampleTimes times = times_for(m.ball_window_s, rate_hz);
    json t = json::array();
    json position = json::array();
    for (std::size_t i = 0; i < times.size(); ++i) {
      t.push_back(times[i]);
      position.push_back(point_to_json(engine::ball_position_at(m.ball, times[i])));
    }
    j["ball"] = {{"t", std::move(t)}, {"position", std::move(position)}};
    j["intercept_s"] = m.intercept_s;
  }
  if (m.kind == engine::ExerciseKind::up_and_over)
    j["height_m"] = plan.exercises.at(static_cast<std::size_t>(m.exercise_index)).height_m;
  return j;
}

}  // namespace

json path_samples_json(const engine::Trajectory& path, const engine::SampleTimes& times,
                       double t_offset_s) {
  json t = json::array();
  json position = json::array();
  json speed = json::array();
  for (std::size_t i = 0; i < times.size(); ++i) {
    const engine::TrajectoryPoint p = path.at(times[i]);
    t.push_back(t_offset_s + times[i]);
    position.push_back(point_to_json(p.position));
    speed.push_back(p.velocity.norm());
  }
  return {{"t", std::move(t)}, {"position", std::move(position)}, {"speed", std::move(speed)}};
}

Result<json> plan_preview_json(const engine::Plan& plan, const engine::RobotConfig& robot,
                               double rate_hz, std::size_t max_samples) {
  return plan_preview_json(
      engine::LoadedPlan{plan, engine::MovementSchedule::from_plan(plan, robot)}, robot, rate_hz,
      max_samples);
}

Result<json> plan_preview_json(const engine::LoadedPlan& loaded, const engine::RobotConfig& robot,
                               double rate_hz, std::size_t max_samples) {
  const engine::Plan& plan = loaded.plan;
  const engine::MovementSchedule& schedule = loaded.schedule;
  if (const std::size_t n = preview_samples(schedule, rate_hz); n > max_samples) {
    return engine::invalid("rate_hz", "rate_hz: the preview at " + json(rate_hz).dump() +
                                          " Hz would have " + std::to_string(n) +
                                          " samples, more than " + std::to_string(max_samples) +
                                          "; lower rate_hz");
  }
  json movements = json::array();
  for (const engine::Movement& m : schedule.movements)
    movements.push_back(movement_preview_json(plan, m, rate_hz));
  return json{{"plan", plan_to_json(plan)},
              {"duration_s", schedule.duration_s},
              {"trials_total", schedule.movements.size()},
              {"home", point_to_json(schedule.home)},
              {"workspace", workspace_json(robot)},
              {"movements", std::move(movements)}};
}

Result<json> plan_preview(const json& body, const engine::RobotConfig& robot) {
  JsonReader r(body, "");
  r.only({"plan", "rate_hz"});
  const double rate_hz = r.number("rate_hz", kDefaultPlanPreviewRateHz, 1.0, 200.0);
  if (!r.ok()) return *r.error();
  if (!r.has("plan")) return Error{engine::ErrorCode::missing_field, "plan is required", "plan"};
  auto plan = load_plan_json(body.at("plan"), "plan", robot);
  if (!plan) return plan.error();
  return plan_preview_json(*plan, robot, rate_hz);
}

}  // namespace bead::server
