#include "server/json/plan_json.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>
#include <utility>
#include <vector>

#include "engine/control/workspace_wall.hpp"
#include "engine/core/number_text.hpp"
#include "engine/device/workspace.hpp"
#include "engine/therapy/intercept_plan.hpp"
#include "engine/therapy/movement_schedule.hpp"
#include "server/json/json_reader.hpp"
#include "server/json/plan_paths.hpp"
#include "server/json/trajectory_json.hpp"
#include "server/json/value_excerpt.hpp"

namespace bead::server {
namespace {

using engine::Exercise;
using engine::ExerciseKind;
using engine::fixed_text;
using engine::number_text;
using engine::point_text;
using engine::TherapyMode;
using engine::TimeMapKind;

constexpr double kMaxFeasibleCapN = 100.0;
constexpr std::size_t kMaxMovements = 2000;
// Plan points keep clear of the soft wall's band inside the device's limits.
const double kWallMarginM = engine::WorkspaceWallConfig{}.margin_m;
// Fork targets closer together than this, as seen from the start, make the choice ambiguous.
constexpr double kMinForkAngleDeg = 20.0;
constexpr double kMaxLaunchDistanceM = 5.0;
constexpr double kMaxLaunchSpeedMPerS = 10.0;

// Which mode fields an exercise takes. An intercept's time is the ball's flight (duration_s),
// so it has no movement timeout.
bool takes_threshold(ExerciseKind kind, TherapyMode mode) {
  return engine::waits_for_initiation(kind, mode);
}
bool takes_initiation_timeout(ExerciseKind, TherapyMode mode) {
  return mode == TherapyMode::active_assisted;
}
bool takes_corridor(ExerciseKind, TherapyMode mode) {
  return mode == TherapyMode::active;
}
bool takes_movement_timeout(ExerciseKind kind, TherapyMode mode) {
  return mode == TherapyMode::active && kind != ExerciseKind::intercept;
}

std::vector<std::string_view> known_fields(ExerciseKind kind, TherapyMode mode) {
  std::vector<std::string_view> known{
      "kind",        "mode",        "duration_s",        "time_map",
      "repetitions", "rest_s",      "stiffness_n_per_m", "damping_ns_per_m",
      "assistance",  "force_cap_n", "return_to_start",   "target_radius_m"};
  switch (kind) {
    case ExerciseKind::point_to_point:
    case ExerciseKind::fork:
      known.insert(known.end(), {"start", "targets"});
      break;
    case ExerciseKind::up_and_over:
      known.insert(known.end(), {"from", "to", "height_m"});
      break;
    case ExerciseKind::superposition:
      known.insert(known.end(), {"start", "target", "switch_at_s", "new_target", "parts"});
      break;
    case ExerciseKind::intercept:
      known.insert(known.end(), {"start", "launch"});
      break;
  }
  if (takes_threshold(kind, mode)) known.push_back("force_threshold_n");
  if (takes_initiation_timeout(kind, mode)) known.push_back("initiation_timeout_s");
  if (takes_corridor(kind, mode)) known.insert(known.end(), {"corridor_m", "stall_s"});
  if (takes_movement_timeout(kind, mode)) known.push_back("movement_timeout_s");
  return known;
}

// Like JsonReader::only, saying which kind and mode the fields are those of.
void only_fields(JsonReader& r, ExerciseKind kind, TherapyMode mode) {
  if (!r.ok()) return;
  const std::vector<std::string_view> known = known_fields(kind, mode);
  for (const auto& [key, value] : r.object().items()) {
    if (std::find(known.begin(), known.end(), key) != known.end()) continue;
    std::string what = std::string(mode == TherapyMode::passive ? "a " : "an ") +
                       std::string(engine::to_string(mode)) + " " +
                       std::string(engine::to_string(kind)) + " exercise";
    if (key == "force_threshold_n")
      what += "; force_threshold_n is for mode \"active_assisted\" and forks in \"active\"";
    else if (key == "initiation_timeout_s")
      what += "; initiation_timeout_s is for mode \"active_assisted\"";
    else if (key == "movement_timeout_s" && kind == ExerciseKind::intercept)
      what += "; an intercept lasts the ball's flight, duration_s";
    else if (key == "corridor_m" || key == "stall_s" || key == "movement_timeout_s")
      what += "; " + key + " is for mode \"active\"";
    std::string list;
    for (std::string_view k : known) list += (list.empty() ? "" : ", ") + std::string(k);
    r.fail(r.field(excerpt(key)), engine::ErrorCode::unknown_field,
           "is not a field of " + what + " (known: " + list + ")");
    return;
  }
}

// Reads `name` as an array of min_size..max_size points [x, y, z].
void read_points(JsonReader& r, std::string_view name, std::size_t min_size, std::size_t max_size,
                 std::vector<Eigen::Vector3d>& out) {
  const nlohmann::json& list = r.array(name, min_size, max_size);
  for (std::size_t i = 0; r.ok() && i < list.size(); ++i) {
    const auto p = point_from_json(list[i]);
    if (!p) {
      r.fail(index_field(r.field(name), i), engine::ErrorCode::invalid_field,
             "must be an array of three numbers [x, y, z] in metres");
      return;
    }
    out.push_back(*p);
  }
}

// The points of an exercise that must lie in the workspace, by field name.
using NamedPoints = std::vector<std::pair<std::string, Eigen::Vector3d>>;

void read_superposition(JsonReader& r, Exercise& e, NamedPoints& points) {
  e.start = r.point("start", Eigen::Vector3d::Zero());
  const Eigen::Vector3d target = r.point("target", std::nullopt);
  e.targets = {target};
  points = {{"start", e.start}, {"target", target}};
  const bool switching = r.has("switch_at_s") || r.has("new_target");
  if (!r.ok()) return;
  if (switching && r.has("parts")) {
    r.fail(r.field("parts"), engine::ErrorCode::invalid_field,
           "cannot be combined with switch_at_s and new_target: give either the parts or the "
           "target switch");
    return;
  }
  if (switching) {
    // Target switching (Flash and Henis): at switch_at_s the hand is sent on to new_target by a
    // second minimum-jerk displacement of the same duration.
    for (const auto& [have, need] :
         {std::pair{"switch_at_s", "new_target"}, std::pair{"new_target", "switch_at_s"}}) {
      if (r.has(have) && !r.has(need)) {
        r.fail(r.field(need), engine::ErrorCode::missing_field,
               std::string("is required with ") + have +
                   " (target switching: at switch_at_s the hand is sent on to new_target)");
        return;
      }
    }
    const double switch_at_s = r.number("switch_at_s", std::nullopt, 0.0, 30.0);
    const Eigen::Vector3d new_target = r.point("new_target", std::nullopt);
    if (!r.ok()) return;
    if (!(switch_at_s > 0.0 && switch_at_s < e.duration_s)) {
      r.fail(r.field("switch_at_s"), engine::ErrorCode::invalid_field,
             "must be after 0 s and before duration_s (" + number_text(e.duration_s) +
                 " s): the target switches during the first movement (got " +
                 number_text(switch_at_s) + ")");
      return;
    }
    e.parts = {{new_target - target, switch_at_s, e.duration_s}};
    points.emplace_back("new_target", new_target);
    return;
  }
  if (!r.has("parts")) {
    r.fail(r.field("parts"), engine::ErrorCode::missing_field,
           "is required: a superposition needs either parts or switch_at_s with new_target");
    return;
  }
  const nlohmann::json& parts = r.array("parts", 1, 8);
  for (std::size_t i = 0; r.ok() && i < parts.size(); ++i) {
    JsonReader pr(parts[i], index_field(r.field("parts"), i));
    pr.only({"displacement", "start_s", "duration_s"});
    engine::SuperpositionPart part;
    part.displacement = pr.point("displacement", std::nullopt);
    part.start_s = pr.number("start_s", std::nullopt, 0.0, 60.0);
    part.duration_s = pr.number("duration_s", e.duration_s, 0.2, 30.0);
    if (!pr.ok()) {
      r.adopt(*pr.error());
      return;
    }
    e.parts.push_back(part);
  }
}

void read_fork_targets(JsonReader& r, Exercise& e) {
  if (r.has("targets") && r.object().at("targets").is_array() &&
      r.object().at("targets").size() < 2) {
    r.fail(r.field("targets"), engine::ErrorCode::invalid_field,
           "must have 2 to 8 entries: a fork offers at least two targets (got " +
               std::to_string(r.object().at("targets").size()) + ")");
    return;
  }
  read_points(r, "targets", 2, 8, e.targets);
}

// A fork's choice is read from the direction of the patient's force (eqs 19-22): each target
// must lie away from the start and in a direction clearly apart from every other.
void check_fork_geometry(JsonReader& r, const Exercise& e) {
  for (std::size_t j = 0; r.ok() && j < e.targets.size(); ++j) {
    const std::string field = index_field(r.field("targets"), j);
    const Eigen::Vector3d vj = e.targets[j] - e.start;
    if (vj.norm() <= e.target_radius_m) {
      r.fail(field, engine::ErrorCode::invalid_field,
             "is " + fixed_text(vj.norm(), 3) + " m from start, within target_radius_m (" +
                 number_text(e.target_radius_m) +
                 " m): a fork's targets must lie away from start, in the direction the "
                 "patient's force chooses them by");
      return;
    }
    for (std::size_t i = 0; i < j; ++i) {
      const Eigen::Vector3d vi = e.targets[i] - e.start;
      const double c = std::clamp(vi.dot(vj) / (vi.norm() * vj.norm()), -1.0, 1.0);
      const double degrees = std::acos(c) * 180.0 / std::numbers::pi;
      if (degrees < kMinForkAngleDeg) {
        r.fail(field, engine::ErrorCode::invalid_field,
               "is " + fixed_text(degrees, 1) + "\u00b0 from targets[" + std::to_string(i) +
                   "] as seen from start; a fork needs at least " + number_text(kMinForkAngleDeg) +
                   "\u00b0 between targets or the choice is ambiguous");
        return;
      }
    }
  }
}

void read_launch(JsonReader& r, const engine::RobotConfig& robot, Exercise& e) {
  if (!r.has("launch")) {
    r.fail(r.field("launch"), engine::ErrorCode::missing_field, "is required");
    return;
  }
  const std::string field = r.field("launch");
  JsonReader lr(r.object().at("launch"), field);
  lr.only({"position", "velocity"});
  e.launch.position = lr.point("position", std::nullopt);
  e.launch.velocity = lr.point("velocity", std::nullopt);
  if (!lr.ok()) {
    r.adopt(*lr.error());
    return;
  }
  if (e.launch.position.norm() > kMaxLaunchDistanceM) {
    r.fail(lr.field("position"), engine::ErrorCode::invalid_field,
           "is " + fixed_text(e.launch.position.norm(), 3) +
               " m from the workspace centre; a ball is launched within " +
               number_text(kMaxLaunchDistanceM) + " m of it");
    return;
  }
  if (e.launch.velocity.norm() > kMaxLaunchSpeedMPerS) {
    r.fail(lr.field("velocity"), engine::ErrorCode::invalid_field,
           "is " + fixed_text(e.launch.velocity.norm(), 3) + " m/s; a ball is launched at " +
               number_text(kMaxLaunchSpeedMPerS) + " m/s at most");
    return;
  }
  // The same search as MovementSchedule::from_plan.
  engine::InterceptSearch search;
  search.window_s = e.duration_s;
  const auto meet = engine::plan_intercept(robot, e.start, e.launch, search);
  if (!meet) {
    r.fail(field, engine::ErrorCode::invalid_field,
           "does not reach the robot: the ball never enters the workspace within duration_s (" +
               number_text(e.duration_s) + " s) after its launch (looking from " +
               number_text(search.min_lead_s) + " s after the launch on, at least " +
               number_text(search.margin_m) + " m inside its limits)");
    return;
  }
  // The planned reach to the meeting point (minimum jerk, peak speed 1.875 D / T) must be
  // within the device's speed cap, or the robot could not take the hand there in time.
  const double distance = (meet->point - e.start).norm();
  const double peak = 1.875 * distance / meet->t_s;
  if (peak > robot.speed_cap_m_per_s) {
    r.fail(field, engine::ErrorCode::invalid_field,
           "is met " + fixed_text(distance, 3) + " m from start " + fixed_text(meet->t_s, 2) +
               " s after its launch: the reach there would peak at " + fixed_text(peak, 2) +
               " m/s, above the device's speed cap of " + number_text(robot.speed_cap_m_per_s) +
               " m/s");
  }
}

void read_mode_fields(JsonReader& r, Exercise& e) {
  if (takes_threshold(e.kind, e.mode))
    e.force_threshold_n = r.number("force_threshold_n", 3.0, 0.5, 50.0);
  if (takes_initiation_timeout(e.kind, e.mode))
    e.initiation_timeout_s = r.number("initiation_timeout_s", 10.0, 0.5, 120.0);
  if (takes_corridor(e.kind, e.mode)) {
    if (r.ok() && r.has("corridor_m") && r.object().at("corridor_m").is_number() &&
        !(r.object().at("corridor_m").get<double>() > 0.0)) {
      r.fail(r.field("corridor_m"), engine::ErrorCode::invalid_field,
             "must be greater than 0 m (got " + r.object().at("corridor_m").dump() +
                 "): the corridor is the room around the path in which the robot leaves the "
                 "hand free; use 0.001 to 0.2 m");
      return;
    }
    e.corridor_m = r.number("corridor_m", 0.02, 0.001, 0.2);
    e.stall_s = r.number("stall_s", 3.0, 0.5, 60.0);
  }
  if (takes_movement_timeout(e.kind, e.mode))
    e.movement_timeout_s = r.number("movement_timeout_s", 120.0, 1.0, 3600.0);
}

// The time map each mode allows: passive runs on the clock (linear or quadratic), an assisted
// movement is replanned on the linear clock, an active bead follows the patient's progress.
engine::Status read_time_map(const JsonReader& r, Exercise& e) {
  e.time_map = {};
  if (e.mode == TherapyMode::active) e.time_map.kind = TimeMapKind::progress;
  if (r.has("time_map")) {
    auto map = time_map_from_json(r.object().at("time_map"), r.field("time_map"));
    if (!map) return map.error();
    e.time_map = *map;
  }
  const std::string f = r.field("time_map.kind");
  switch (e.mode) {
    case TherapyMode::passive:
      if (e.time_map.kind == TimeMapKind::progress) {
        return engine::invalid(f, f + ": progress needs mode \"active\" (the bead follows the "
                                      "patient's progress); a passive bead runs on the clock");
      }
      break;
    case TherapyMode::active_assisted:
      if (e.time_map.kind == TimeMapKind::progress) {
        return engine::invalid(f, f + ": progress needs mode \"active\" (the bead follows the "
                                      "patient's progress); an active_assisted bead runs on "
                                      "the clock");
      }
      if (e.time_map.kind == TimeMapKind::quadratic) {
        return engine::invalid(
            f, f + ": quadratic is not available in mode \"active_assisted\": the assisted "
                   "movement is replanned from the hand's state as a general quintic (Fligge "
                   "eq 6) on the linear clock; use \"linear\"");
      }
      break;
    case TherapyMode::active:
      if (e.time_map.kind != TimeMapKind::progress) {
        return engine::invalid(f, f + ": mode \"active\" needs \"progress\" (got \"" +
                                      engine::to_string(e.time_map.kind) +
                                      "\"): the active bead follows the patient's progress");
      }
      break;
  }
  return engine::check_time_map(e.time_map, e.duration_s, r.field("time_map"));
}

// `plan_cap_n` is the plan's own force cap (its force_cap_n), which bounds the exercise's.
engine::Result<Exercise> exercise_from_json(const nlohmann::json& j, const std::string& path,
                                            const engine::RobotConfig& robot, double plan_cap_n) {
  JsonReader r(j, path);
  Exercise e;
  const std::string kind =
      r.one_of("kind", std::nullopt,
               {"point_to_point", "up_and_over", "superposition", "fork", "intercept"});
  const std::string mode = r.one_of("mode", "passive", {"passive", "active_assisted", "active"});
  if (!r.ok()) return *r.error();
  engine::exercise_kind_from_string(kind, e.kind);
  engine::therapy_mode_from_string(mode, e.mode);
  if (e.kind == ExerciseKind::fork && e.mode == TherapyMode::passive) {
    const std::string f = r.field("mode");
    return engine::invalid(
        f, f + ": a fork needs mode \"active_assisted\" or \"active\" (got \"passive\"" +
               (r.has("mode") ? "" : ", the default") +
               "): the patient chooses the target, and the robot cannot move the arm passively "
               "to a choice it does not know");
  }
  only_fields(r, e.kind, e.mode);

  e.return_to_start = r.boolean("return_to_start", false);
  e.duration_s = r.number("duration_s", 2.0, 0.2, 30.0);
  e.repetitions = static_cast<int>(r.integer("repetitions", 1, 1, 100));
  e.rest_s = r.number("rest_s", 0.5, 0.0, 60.0);
  e.stiffness_n_per_m = r.number("stiffness_n_per_m", 1000.0, 0.0, 5000.0);
  e.damping_ns_per_m = r.number("damping_ns_per_m", 40.0, 0.0, 500.0);
  e.assistance = r.number("assistance", 1.0, 0.0, 1.0);
  e.force_cap_n = r.number("force_cap_n", kMaxFeasibleCapN, 1.0, kMaxFeasibleCapN);
  e.target_radius_m = r.number("target_radius_m", 0.02, 0.005, 0.1);
  read_mode_fields(r, e);
  if (!r.ok()) return *r.error();

  NamedPoints points;
  switch (e.kind) {
    case ExerciseKind::point_to_point:
      e.start = r.point("start", Eigen::Vector3d::Zero());
      read_points(r, "targets", 1, 50, e.targets);
      break;
    case ExerciseKind::up_and_over:
      e.start = r.point("from", Eigen::Vector3d::Zero());
      e.targets = {r.point("to", std::nullopt)};
      e.height_m = r.number("height_m", std::nullopt, 0.01, 0.3);
      points = {{"from", e.start}, {"to", e.targets.front()}};
      break;
    case ExerciseKind::superposition:
      read_superposition(r, e, points);
      break;
    case ExerciseKind::fork:
      e.start = r.point("start", Eigen::Vector3d::Zero());
      read_fork_targets(r, e);
      break;
    case ExerciseKind::intercept:
      e.start = r.point("start", Eigen::Vector3d::Zero());
      break;
  }
  if (!r.ok()) return *r.error();
  if (points.empty()) {
    points.emplace_back("start", e.start);
    for (std::size_t i = 0; i < e.targets.size(); ++i)
      points.emplace_back(index_field("targets", i), e.targets[i]);
  }

  if (auto st = read_time_map(r, e); !st) return st.error();

  if (takes_threshold(e.kind, e.mode)) {
    const double cap = std::min({e.force_cap_n, plan_cap_n, robot.force_cap_n});
    if (e.force_threshold_n >= cap) {
      const std::string f = r.field("force_threshold_n");
      const char* which = cap == e.force_cap_n ? "force_cap_n"
                          : cap == plan_cap_n  ? "the plan's force_cap_n"
                                               : "the device's cap";
      return engine::invalid(
          f, f + ": " + number_text(e.force_threshold_n) + " N is at or above the force cap of " +
                 number_text(cap) + " N (" + which +
                 "); the patient's initiating force must be below the force cap");
    }
  }

  for (const auto& [name, p] : points) {
    if (const std::string why = engine::workspace_violation(robot, p, kWallMarginM); !why.empty())
      return engine::invalid(r.field(name), r.field(name) + " " + why);
  }
  if (e.kind == ExerciseKind::up_and_over) {
    const Eigen::Vector3d apex =
        0.5 * (e.start + e.targets.front()) + e.height_m * Eigen::Vector3d::UnitZ();
    if (const std::string why = engine::workspace_violation(robot, apex, kWallMarginM);
        !why.empty()) {
      const std::string f = r.field("height_m");
      return engine::invalid(f, f + ": the path's apex " + point_text(apex) +
                                    " (height_m above the midpoint of from and to) " + why);
    }
  }
  if (e.kind == ExerciseKind::fork) check_fork_geometry(r, e);
  // A single target at the start gives no direction to push toward: it would never initiate.
  if (e.mode == TherapyMode::active_assisted && e.kind != ExerciseKind::fork &&
      e.kind != ExerciseKind::intercept && r.ok()) {
    const double d = (e.targets.front() - e.start).norm();
    if (d <= e.target_radius_m) {
      const std::string name = e.kind == ExerciseKind::up_and_over     ? "to"
                               : e.kind == ExerciseKind::superposition ? "target"
                                                                       : "targets[0]";
      r.fail(r.field(name), engine::ErrorCode::invalid_field,
             "is " + fixed_text(d, 3) +
                 " m from the start, within target_radius_m: an "
                 "active_assisted movement needs a direction to push toward");
    }
  }
  if (e.kind == ExerciseKind::intercept) read_launch(r, robot, e);
  if (!r.ok()) return *r.error();
  return e;
}

nlohmann::json exercise_to_json(const Exercise& e) {
  nlohmann::json j = {{"kind", std::string(engine::to_string(e.kind))},
                      {"mode", std::string(engine::to_string(e.mode))},
                      {"return_to_start", e.return_to_start},
                      {"duration_s", e.duration_s},
                      {"time_map", time_map_to_json(e.time_map)},
                      {"repetitions", e.repetitions},
                      {"rest_s", e.rest_s},
                      {"stiffness_n_per_m", e.stiffness_n_per_m},
                      {"damping_ns_per_m", e.damping_ns_per_m},
                      {"assistance", e.assistance},
                      {"force_cap_n", e.force_cap_n},
                      {"target_radius_m", e.target_radius_m}};
  const Eigen::Vector3d first = e.targets.empty() ? e.start : e.targets.front();
  nlohmann::json targets = nlohmann::json::array();
  for (const auto& t : e.targets) targets.push_back(point_to_json(t));
  switch (e.kind) {
    case ExerciseKind::point_to_point:
    case ExerciseKind::fork:
      j["start"] = point_to_json(e.start);
      j["targets"] = targets;
      break;
    case ExerciseKind::up_and_over:
      j["from"] = point_to_json(e.start);
      j["to"] = point_to_json(first);
      j["height_m"] = e.height_m;
      break;
    case ExerciseKind::superposition: {
      // Target switching is written as the one part it is read into.
      nlohmann::json parts = nlohmann::json::array();
      for (const auto& p : e.parts) {
        parts.push_back({{"displacement", point_to_json(p.displacement)},
                         {"start_s", p.start_s},
                         {"duration_s", p.duration_s}});
      }
      j["start"] = point_to_json(e.start);
      j["target"] = point_to_json(first);
      j["parts"] = parts;
      break;
    }
    case ExerciseKind::intercept:
      j["start"] = point_to_json(e.start);
      j["launch"] = {{"position", point_to_json(e.launch.position)},
                     {"velocity", point_to_json(e.launch.velocity)}};
      break;
  }
  if (takes_threshold(e.kind, e.mode)) j["force_threshold_n"] = e.force_threshold_n;
  if (takes_initiation_timeout(e.kind, e.mode)) j["initiation_timeout_s"] = e.initiation_timeout_s;
  if (takes_corridor(e.kind, e.mode)) {
    j["corridor_m"] = e.corridor_m;
    j["stall_s"] = e.stall_s;
  }
  if (takes_movement_timeout(e.kind, e.mode)) j["movement_timeout_s"] = e.movement_timeout_s;
  return j;
}

}  // namespace

engine::Result<engine::Plan> plan_from_json(const nlohmann::json& j, const std::string& path,
                                            const engine::RobotConfig& robot) {
  JsonReader r(j, path);
  r.only({"force_cap_n", "exercises"});
  engine::Plan plan;
  plan.force_cap_n = r.number("force_cap_n", kMaxFeasibleCapN, 1.0, kMaxFeasibleCapN);
  const nlohmann::json& exercises = r.array("exercises", 1, 20);
  if (!r.ok()) return *r.error();
  for (std::size_t i = 0; i < exercises.size(); ++i) {
    auto e = exercise_from_json(exercises[i], index_field(r.field("exercises"), i), robot,
                                plan.force_cap_n);
    if (!e) return e.error();
    plan.exercises.push_back(std::move(*e));
  }
  // Expanded no further than one movement too many.
  const auto schedule = engine::MovementSchedule::from_plan(plan, robot, kMaxMovements);
  if (schedule.movements.size() > kMaxMovements) {
    return engine::invalid(r.field("exercises"),
                           r.field("exercises") + " add up to more than " +
                               std::to_string(kMaxMovements) +
                               " movements (repetitions × targets, with returns); a session "
                               "may have at most " +
                               std::to_string(kMaxMovements));
  }
  if (auto st = check_plan_paths(plan, schedule, robot, kWallMarginM, r.field("exercises")); !st)
    return st.error();
  return plan;
}

nlohmann::json plan_to_json(const engine::Plan& plan) {
  nlohmann::json exercises = nlohmann::json::array();
  for (const Exercise& e : plan.exercises) exercises.push_back(exercise_to_json(e));
  return {{"force_cap_n", plan.force_cap_n}, {"exercises", exercises}};
}

nlohmann::json movement_to_json(const engine::Movement& m) {
  nlohmann::json offered = nlohmann::json::array();
  for (std::size_t i = 0; i < m.option_count(); ++i) offered.push_back(point_to_json(m.option(i)));
  return {{"index", m.index},
          {"exercise", m.exercise_index},
          {"kind", std::string(engine::to_string(m.kind))},
          {"mode", std::string(engine::to_string(m.mode))},
          {"from", point_to_json(m.path.start())},
          {"to", point_to_json(m.path.end())},
          {"targets", offered},
          {"start_s", m.start_s},
          {"duration_s", m.path.duration_s()},
          {"is_return", m.is_return}};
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
