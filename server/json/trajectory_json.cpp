#include "server/json/trajectory_json.hpp"

#include "server/json/json_reader.hpp"

namespace bead::server {
namespace {

using engine::TimeMapKind;
using engine::TrajectoryKind;
using engine::TrajectorySpec;
using nlohmann::json;

void read_boundary(JsonReader& parent, std::string_view name, engine::BoundaryState& state) {
  if (!parent.ok()) return;
  const std::string field = parent.field(name);
  if (!parent.has(name)) {
    parent.fail(field, engine::ErrorCode::missing_field, "is required");
    return;
  }
  // The caller's object holds the field; read it through a reader of its own.
  const json& object = parent.object().at(std::string(name));
  JsonReader r(object, field);
  r.only({"p", "v", "a"});
  state.p = r.point("p", std::nullopt);
  state.v = r.point("v", Eigen::Vector3d::Zero());
  state.a = r.point("a", Eigen::Vector3d::Zero());
  if (!r.ok()) parent.adopt(*r.error());
}

engine::Result<TrajectorySpec> spec_from_json(const json& j, const std::string& path,
                                              bool component, int depth) {
  JsonReader r(j, path);
  TrajectorySpec spec;
  const std::string kind = r.one_of(
      "kind", std::nullopt, {"min_jerk", "quintic", "tau7", "up_and_over", "superposition"});
  if (!r.ok()) return *r.error();
  engine::trajectory_kind_from_string(kind, spec.kind);

  if (spec.kind == TrajectoryKind::superposition) {
    if (component) {
      r.only({"kind", "components", "start_s"});
    } else {
      r.only({"kind", "components"});
    }
    spec.start_s = r.finite_number("start_s", 0.0);
    if (depth >= engine::TrajectoryLimits::kMaxNesting) {
      r.fail(path, engine::ErrorCode::invalid_field,
             "nests superpositions more than " +
                 std::to_string(engine::TrajectoryLimits::kMaxNesting) + " deep");
    }
    const json& components = r.array("components", 1, engine::TrajectoryLimits::kMaxComponents);
    if (!r.ok()) return *r.error();
    for (std::size_t i = 0; i < components.size(); ++i) {
      auto c =
          spec_from_json(components[i], index_field(r.field("components"), i), true, depth + 1);
      if (!c) return c.error();
      spec.components.push_back(std::move(*c));
    }
    return spec;
  }

  std::vector<std::string_view> known{"kind", "from", "to", "duration_s", "time_map"};
  if (component) known.push_back("start_s");
  if (spec.kind == TrajectoryKind::tau7 || spec.kind == TrajectoryKind::up_and_over)
    known.push_back("mid_velocity_ratio");
  if (spec.kind == TrajectoryKind::up_and_over) known.push_back("height_m");
  r.only(known);
  if (spec.kind == TrajectoryKind::quintic) {
    read_boundary(r, "from", spec.from);
    read_boundary(r, "to", spec.to);
  } else {
    spec.from.p = r.point("from", std::nullopt);
    spec.to.p = r.point("to", std::nullopt);
  }
  spec.duration_s = r.finite_number("duration_s", std::nullopt);
  spec.start_s = r.finite_number("start_s", 0.0);
  spec.mid_velocity_ratio =
      r.finite_number("mid_velocity_ratio", engine::OddTau7::kMinimumJerkRatio);
  if (spec.kind == TrajectoryKind::up_and_over)
    spec.height_m = r.finite_number("height_m", std::nullopt);
  if (!r.ok()) return *r.error();
  if (r.has("time_map")) {
    auto map = time_map_from_json(r.object().at("time_map"), r.field("time_map"));
    if (!map) return map.error();
    spec.time_map = *map;
  }
  return spec;
}

}  // namespace

engine::Result<engine::TimeMapSpec> time_map_from_json(const json& j, const std::string& path) {
  JsonReader r(j, path);
  const std::string kind = r.one_of("kind", "linear", {"linear", "quadratic", "progress"});
  engine::TimeMapSpec map;
  if (kind == "quadratic") {
    r.only({"kind", "b_per_s"});
    map.kind = TimeMapKind::quadratic;
    map.b_per_s = r.finite_number("b_per_s", std::nullopt);
  } else {
    r.only({"kind"});
    map.kind = kind == "progress" ? TimeMapKind::progress : TimeMapKind::linear;
  }
  if (!r.ok()) return *r.error();
  return map;
}

engine::Result<TrajectorySpec> trajectory_spec_from_json(const json& j, const std::string& path) {
  return spec_from_json(j, path, false, 0);
}

engine::Result<engine::Trajectory> trajectory_from_json(const json& j, const std::string& path) {
  auto spec = trajectory_spec_from_json(j, path);
  if (!spec) return spec.error();
  return engine::Trajectory::build(*spec, path);
}

json time_map_to_json(const engine::TimeMapSpec& map) {
  json j = {{"kind", engine::to_string(map.kind)}};
  if (map.kind == TimeMapKind::quadratic) j["b_per_s"] = map.b_per_s;
  return j;
}

json trajectory_preview_json(const engine::Trajectory& trajectory,
                             const engine::SampleTimes& times) {
  json t = json::array();
  json position = json::array();
  json velocity = json::array();
  json acceleration = json::array();
  json speed = json::array();
  for (std::size_t i = 0; i < times.size(); ++i) {
    const engine::TrajectoryPoint p = trajectory.at(times[i]);
    t.push_back(times[i]);
    position.push_back(point_to_json(p.position));
    velocity.push_back(point_to_json(p.velocity));
    acceleration.push_back(point_to_json(p.acceleration));
    speed.push_back(p.velocity.norm());
  }
  return {{"duration_s", trajectory.duration_s()},
          {"jerk_cost", trajectory.jerk_cost()},
          {"path_length_m", trajectory.path_length_m()},
          {"start", point_to_json(trajectory.start())},
          {"end", point_to_json(trajectory.end())},
          {"samples", times.size()},
          {"t", std::move(t)},
          {"position", std::move(position)},
          {"velocity", std::move(velocity)},
          {"acceleration", std::move(acceleration)},
          {"speed", std::move(speed)}};
}

}  // namespace bead::server
