#include "server/plan_json.hpp"

#include "engine/control/workspace.hpp"
#include "engine/control/workspace_wall.hpp"
#include "engine/therapy/movement_schedule.hpp"
#include "server/json_reader.hpp"
#include "server/trajectory_json.hpp"

namespace bead::server {
namespace {

using engine::Error;
using engine::Exercise;

constexpr double kMaxFeasibleCapN = 100.0;
constexpr std::size_t kMaxMovements = 2000;
// Plan points keep clear of the soft wall's band inside the device's limits.
const double kWallMarginM = engine::WorkspaceWallConfig{}.margin_m;

engine::Result<Exercise> exercise_from_json(const nlohmann::json& j, const std::string& path,
                                            const engine::RobotConfig& robot) {
  JsonReader r(j, path);
  r.only({"kind", "mode", "start", "targets", "return_to_start", "duration_s", "time_map",
          "repetitions", "rest_s", "stiffness_n_per_m", "damping_ns_per_m", "assistance",
          "force_cap_n"});
  Exercise e;
  r.one_of("kind", std::nullopt, {"point_to_point"});
  r.one_of("mode", "passive", {"passive"});
  e.start = r.point("start", Eigen::Vector3d::Zero());
  const nlohmann::json& targets = r.array("targets", 1, 50);
  for (std::size_t i = 0; r.ok() && i < targets.size(); ++i) {
    const std::string field = r.field("targets") + "[" + std::to_string(i) + "]";
    const auto p = point_from_json(targets[i]);
    if (!p) {
      r.fail(field, "invalid_field", "must be an array of three numbers [x, y, z] in metres");
      break;
    }
    e.targets.push_back(*p);
  }
  e.return_to_start = r.boolean("return_to_start", false);
  e.duration_s = r.number("duration_s", 2.0, 0.2, 30.0);
  e.repetitions = static_cast<int>(r.integer("repetitions", 1, 1, 100));
  e.rest_s = r.number("rest_s", 0.5, 0.0, 60.0);
  e.stiffness_n_per_m = r.number("stiffness_n_per_m", 1000.0, 0.0, 5000.0);
  e.damping_ns_per_m = r.number("damping_ns_per_m", 40.0, 0.0, 500.0);
  e.assistance = r.number("assistance", 1.0, 0.0, 1.0);
  e.force_cap_n = r.number("force_cap_n", kMaxFeasibleCapN, 1.0, kMaxFeasibleCapN);
  if (!r.ok()) return *r.error();
  if (r.has("time_map")) {
    auto map = time_map_from_json(j.at("time_map"), r.field("time_map"));
    if (!map) return map.error();
    e.time_map = *map;
  }
  if (e.time_map.kind == engine::TimeMapKind::progress) {
    const std::string f = r.field("time_map.kind");
    return engine::invalid(f, f + ": progress needs mode \"active\" (the bead follows the "
                                  "patient's progress); a passive bead runs on the clock");
  }
  if (auto st = engine::check_time_map(e.time_map, e.duration_s, r.field("time_map")); !st)
    return st.error();

  if (const std::string why = engine::workspace_violation(robot, e.start, kWallMarginM);
      !why.empty())
    return engine::invalid(r.field("start"), r.field("start") + " " + why);
  for (std::size_t i = 0; i < e.targets.size(); ++i) {
    if (const std::string why = engine::workspace_violation(robot, e.targets[i], kWallMarginM);
        !why.empty()) {
      const std::string field = r.field("targets") + "[" + std::to_string(i) + "]";
      return engine::invalid(field, field + " " + why);
    }
  }
  return e;
}

}  // namespace

engine::Result<engine::Plan> plan_from_json(const nlohmann::json& j, const std::string& path,
                                            const engine::RobotConfig& robot) {
  JsonReader r(j, path);
  r.only({"exercises"});
  const nlohmann::json& exercises = r.array("exercises", 1, 20);
  if (!r.ok()) return *r.error();
  engine::Plan plan;
  for (std::size_t i = 0; i < exercises.size(); ++i) {
    auto e = exercise_from_json(exercises[i], r.field("exercises") + "[" + std::to_string(i) + "]",
                                robot);
    if (!e) return e.error();
    plan.exercises.push_back(std::move(*e));
  }
  const std::size_t movements = engine::MovementSchedule::from_plan(plan).movements.size();
  if (movements > kMaxMovements) {
    return engine::invalid(r.field("exercises"), r.field("exercises") + " add up to " +
                                                     std::to_string(movements) +
                                                     " movements; a session may have at most " +
                                                     std::to_string(kMaxMovements));
  }
  return plan;
}

nlohmann::json plan_to_json(const engine::Plan& plan) {
  nlohmann::json exercises = nlohmann::json::array();
  for (const Exercise& e : plan.exercises) {
    nlohmann::json targets = nlohmann::json::array();
    for (const auto& t : e.targets) targets.push_back(point_to_json(t));
    exercises.push_back({{"kind", "point_to_point"},
                         {"mode", "passive"},
                         {"start", point_to_json(e.start)},
                         {"targets", targets},
                         {"return_to_start", e.return_to_start},
                         {"duration_s", e.duration_s},
                         {"time_map", time_map_to_json(e.time_map)},
                         {"repetitions", e.repetitions},
                         {"rest_s", e.rest_s},
                         {"stiffness_n_per_m", e.stiffness_n_per_m},
                         {"damping_ns_per_m", e.damping_ns_per_m},
                         {"assistance", e.assistance},
                         {"force_cap_n", e.force_cap_n}});
  }
  return {{"exercises", exercises}};
}

nlohmann::json demo_plan_json() {
  return nlohmann::json::parse(R"({"exercises": [{"kind": "point_to_point", "mode": "passive",
    "targets": [[0.12, 0, 0], [0, 0.1, 0.05]], "return_to_start": true, "duration_s": 1.5,
    "repetitions": 2}]})");
}

nlohmann::json demo_patient_model_json() {
  return {{"strength", 0}, {"seed", 7}};
}

}  // namespace bead::server
