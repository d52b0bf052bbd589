#include "engine/trajectory/trajectory_compiler.hpp"

#include <cmath>

#include "engine/core/number_text.hpp"

namespace bead::engine {
namespace {

using L = TrajectoryLimits;

std::string join(const std::string& path, const std::string& name) {
  return path.empty() ? name : path + "." + name;
}

Status check_vector(const Eigen::Vector3d& v, double limit, const char* unit,
                    const std::string& field) {
  for (int i = 0; i < 3; ++i) {
    if (!std::isfinite(v[i]) || std::abs(v[i]) > limit) {
      return invalid(field, field + "[" + std::to_string(i) + "]: " + number_text(v[i]) +
                                " must be a finite number within +-" + number_text(limit) + " " +
                                unit);
    }
  }
  return Ok{};
}

Status check_range(double value, double min, double max, const char* unit, const std::string& field,
                   const char* why = nullptr) {
  if (std::isfinite(value) && value >= min && value <= max) return Ok{};
  std::string message = field + ": " + number_text(value) + " is outside [" + number_text(min) +
                        ", " + number_text(max) + "]" + (*unit ? " " : "") + unit;
  if (why) message += std::string(" (") + why + ")";
  return invalid(field, message);
}

Status check_boundary(const BoundaryState& s, bool with_rates, const std::string& field) {
  const std::string p_field = with_rates ? field + ".p" : field;
  if (auto st = check_vector(s.p, L::kMaxCoordinateM, "m", p_field); !st) return st;
  if (!with_rates) return Ok{};
  if (auto st = check_vector(s.v, L::kMaxSpeedMPerS, "m/s", field + ".v"); !st) return st;
  return check_vector(s.a, L::kMaxAccelerationMPerS2, "m/s^2", field + ".a");
}

Status check_duration(double d, const std::string& field) {
  if (std::isfinite(d) && !(d > 0.0)) {
    return invalid(field, field + ": " + number_text(d) + " must be greater than 0 s");
  }
  return check_range(d, L::kMinDurationS, L::kMaxDurationS, "s", field);
}

Result<TrajectorySegment> compile_movement(const TrajectorySpec& spec, const std::string& path) {
  const bool is_quintic = spec.kind == TrajectoryKind::quintic;
  if (auto st = check_boundary(spec.from, is_quintic, join(path, "from")); !st) return st.error();
  if (auto st = check_boundary(spec.to, is_quintic, join(path, "to")); !st) return st.error();
  if (auto st = check_duration(spec.duration_s, join(path, "duration_s")); !st) return st.error();
  const bool has_tau7 =
      spec.kind == TrajectoryKind::tau7 || spec.kind == TrajectoryKind::up_and_over;
  if (has_tau7) {
    if (auto st = check_range(spec.mid_velocity_ratio, 0.0, OddTau7::kMaxMonotonicRatio, "",
                              join(path, "mid_velocity_ratio"),
                              "outside it the movement reverses on its way");
        !st)
      return st.error();
  }
  if (spec.kind == TrajectoryKind::up_and_over) {
    if (auto st = check_range(spec.height_m, -L::kMaxHeightM, L::kMaxHeightM, "m",
                              join(path, "height_m"));
        !st)
      return st.error();
  }
  const std::string map_field = join(path, "time_map");
  if (auto st = check_time_map(spec.time_map, spec.duration_s, map_field); !st) return st.error();
  if (is_quintic && spec.time_map.kind != TimeMapKind::linear &&
      !(spec.from.at_rest() && spec.to.at_rest())) {
    return invalid(map_field + ".kind",
                   map_field + ".kind: " + to_string(spec.time_map.kind) +
                       " needs a movement that starts and ends at rest, and this quintic has a "
                       "non-zero boundary velocity or acceleration (the map would change them); "
                       "use \"linear\"");
  }

  TrajectorySegment s;
  s.duration_s = spec.duration_s;
  s.time_map = TimeMap(spec.time_map, spec.duration_s);
  s.progress_driven = spec.time_map.kind == TimeMapKind::progress;
  s.from = spec.from.p;
  s.to = spec.to.p;
  s.field = path;
  s.starts_at_rest = spec.from.at_rest();
  s.ends_at_rest = spec.to.at_rest();
  switch (spec.kind) {
    case TrajectoryKind::min_jerk:
      s.shape = TrajectorySegment::Shape::min_jerk;
      break;
    case TrajectoryKind::tau7:
      s.shape = TrajectorySegment::Shape::tau7;
      s.tau7 = OddTau7(spec.mid_velocity_ratio);
      break;
    case TrajectoryKind::up_and_over:
      s.shape = TrajectorySegment::Shape::up_and_over;
      s.tau7 = OddTau7(spec.mid_velocity_ratio);
      s.height_m = spec.height_m;
      break;
    case TrajectoryKind::quintic:
      s.shape = TrajectorySegment::Shape::quintic;
      s.quintic = Quintic(spec.from, spec.to, spec.duration_s);
      break;
    case TrajectoryKind::superposition:
      break;
  }
  return s;
}

Status flatten(const TrajectorySpec& spec, const std::string& path, double offset_s, int depth,
               std::vector<TrajectorySegment>& out) {
  if (spec.kind != TrajectoryKind::superposition) {
    auto s = compile_movement(spec, path);
    if (!s) return s.error();
    s->start_s = offset_s;
    s->relative = !out.empty();
    out.push_back(std::move(*s));
    return Ok{};
  }
  if (depth >= L::kMaxNesting) {
    return invalid(path, path + ": superpositions may be nested at most " +
                             std::to_string(L::kMaxNesting) + " deep");
  }
  const std::string list_field = join(path, "components");
  if (spec.components.empty()) {
    return invalid(list_field, list_field + " must have at least one component");
  }
  for (std::size_t i = 0; i < spec.components.size(); ++i) {
    const TrajectorySpec& c = spec.components[i];
    const std::string field = list_field + "[" + std::to_string(i) + "]";
    if (auto st = check_range(c.start_s, 0.0, L::kMaxDurationS, "s", join(field, "start_s")); !st)
      return st;
    if (c.time_map.kind == TimeMapKind::progress) {
      const std::string f = join(field, "time_map.kind");
      return invalid(f, f + ": progress is not allowed inside a superposition (one caller's tau "
                            "cannot drive movements with different start times)");
    }
    if (auto st = flatten(c, field, offset_s + c.start_s, depth + 1, out); !st) return st;
    if (out.size() > L::kMaxComponents) {
      return invalid(list_field, list_field + ": a superposition may have at most " +
                                     std::to_string(L::kMaxComponents) +
                                     " movements, nested ones included");
    }
  }
  return Ok{};
}

// Superposition adds each later component's displacement from its start time on and holds it
// after its end: a component that starts or ends moving would make the sum's velocity jump.
Status check_continuity(const std::vector<TrajectorySegment>& segments, const std::string& path) {
  double end_s = 0.0;
  for (const auto& s : segments) end_s = std::max(end_s, s.start_s + s.duration_s);
  for (const TrajectorySegment& s : segments) {
    if (s.relative && !s.starts_at_rest) {
      const std::string f = join(s.field, "from");
      return invalid(f, f +
                            ": a later component must start at rest (v and a zero): its "
                            "displacement is added from start_s " +
                            number_text(s.start_s) + " s on, so the path's velocity would jump");
    }
    const double own_end = s.start_s + s.duration_s;
    if (!s.ends_at_rest && own_end < end_s) {
      const std::string f = join(s.field, "to");
      return invalid(f, f + ": this component ends moving at " + number_text(own_end) +
                            " s, before the superposition ends at " + number_text(end_s) +
                            " s; after its end it holds still, so the path's velocity would jump");
    }
  }
  if (end_s > L::kMaxDurationS) {
    const std::string f = join(path, "components");
    return invalid(f, f + " end at " + number_text(end_s) + " s, after the limit of " +
                          number_text(L::kMaxDurationS) + " s");
  }
  return Ok{};
}

}  // namespace

Result<std::vector<TrajectorySegment>> compile_trajectory(const TrajectorySpec& spec,
                                                          const std::string& path) {
  if (spec.start_s != 0.0) {
    const std::string f = join(path, "start_s");
    return invalid(f, f + " applies only to a component of a superposition");
  }
  std::vector<TrajectorySegment> segments;
  if (auto st = flatten(spec, path, 0.0, 0, segments); !st) return st.error();
  if (auto st = check_continuity(segments, path); !st) return st.error();
  return segments;
}

}  // namespace bead::engine
