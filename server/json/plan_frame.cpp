#include "server/json/plan_frame.hpp"

#include <cmath>
#include <cstdio>
#include <optional>
#include <set>

#include "server/json/json_reader.hpp"
#include "server/json/plan_schema.hpp"
#include "server/json/value_excerpt.hpp"

namespace bead::server {
namespace {

using nlohmann::json;

const Eigen::Vector3d& direction_of(std::string_view name) {
  static const Eigen::Vector3d kDirections[] = {
      Eigen::Vector3d::UnitX(), -Eigen::Vector3d::UnitX(), -Eigen::Vector3d::UnitY(),
      Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ(),  -Eigen::Vector3d::UnitZ()};
  for (std::size_t i = 0; i < std::size(kReachDirectionNames); ++i)
    if (kReachDirectionNames[i] == name) return kDirections[i];
  static const Eigen::Vector3d kNone = Eigen::Vector3d::Zero();
  return kNone;
}

std::string names_text() {
  std::string text;
  for (std::string_view name : kReachDirectionNames) {
    if (!text.empty()) text += ", ";
    text += name;
  }
  return text;
}

std::string centimetres(double m) {
  char text[32];
  std::snprintf(text, sizeof text, "%.1f cm", m * 100.0);
  return text;
}

class Framer {
 public:
  Framer(const PatientFrame& frame, bool mirror) : frame_(frame), mirror_(mirror) {}

  std::optional<engine::Error> error;
  std::vector<PlanWarning> warnings;
  int resolved = 0;

  // A point that is only mirrored (a displacement, a ball's launch).
  void mirror_point(json& value) const {
    if (mirror_ && value.is_array() && value.size() == 3 && value[1].is_number())
      value[1] = -value[1].get<double>();
  }

  void place(json& value, const std::string& field) {
    if (value.is_object()) {
      if (auto p = resolve(value, field)) value = point_to_json(*p);
      if (error) return;
    } else {
      mirror_point(value);
    }
    if (!frame_.calibrated || frame_.workspace == nullptr) return;
    const auto p = point_from_json(value);
    if (!p) return;
    const double beyond = frame_.workspace->beyond_by(*p);
    if (beyond > kWarnBeyondM) {
      warnings.push_back({field, "is " + centimetres(beyond) +
                                     " beyond the patient's calibrated reach; check that they "
                                     "can get there, or recalibrate their reach"});
    }
  }

 private:
  static constexpr double kWarnBeyondM = 0.01;

  void fail(std::string field, std::string message) {
    if (!error) error = engine::Error{engine::ErrorCode::invalid_field, std::move(message), field};
  }

  std::optional<Eigen::Vector3d> direction(const json& value, const std::string& field) {
    Eigen::Vector3d d = Eigen::Vector3d::Zero();
    if (value.is_string()) {
      const std::string text = value.get<std::string>();
      std::size_t begin = 0;
      while (begin <= text.size()) {
        const std::size_t end = std::min(text.find('-', begin), text.size());
        const std::string_view name(text.data() + begin, end - begin);
        const Eigen::Vector3d& unit = direction_of(name);
        if (unit.isZero()) {
          fail(field, "names an unknown direction \"" + std::string(name) + "\" in " +
                          value_excerpt(value) + "; use " + names_text() +
                          ", joined by '-' (\"forward-right\"), or [x, y, z]");
          return std::nullopt;
        }
        d += unit;
        begin = end + 1;
      }
      if (mirror_) d.y() = -d.y();
    } else if (auto v = point_from_json(value)) {
      d = *v;
      if (mirror_) d.y() = -d.y();
    } else {
      fail(field, "must be a direction's name (" + names_text() +
                      ", joined by '-') or [x, y, z] (got " + value_excerpt(value) + ")");
      return std::nullopt;
    }
    if (d.norm() < 1e-9) {
      fail(field, "points nowhere (" + value_excerpt(value) +
                      "): its parts cancel out; give a direction such as \"forward\"");
      return std::nullopt;
    }
    return d.normalized();
  }

  std::optional<Eigen::Vector3d> resolve(const json& value, const std::string& field) {
    JsonReader r(value, field);
    r.only({"reach_percent", "direction"});
    const double percent = r.number("reach_percent", std::nullopt, 0.0, kMaxReachPercent);
    if (!r.ok()) {
      error = *r.error();
      return std::nullopt;
    }
    if (frame_.workspace == nullptr) {
      fail(field, "is given relative to the patient's reach, and " + frame_.calibrate_hint);
      return std::nullopt;
    }
    ++resolved;
    const engine::ReachWorkspace& w = *frame_.workspace;
    if (!value.contains("direction")) {
      if (percent == 0.0) return w.centre;
      fail(r.field("direction"), "is required with a reach_percent above 0 (which way to reach)");
      return std::nullopt;
    }
    const auto d = direction(value.at("direction"), r.field("direction"));
    if (!d) return std::nullopt;
    return w.centre + (percent / 100.0) * w.reach_along(*d) * *d;
  }

  const PatientFrame& frame_;
  bool mirror_;
};

// Each of the exercise's point fields (a name two kinds share counted once).
void frame_exercise(Framer& framer, json& exercise, const std::string& field) {
  std::set<std::string_view> seen;
  for (const PlanField& f : exercise_fields()) {
    if (f.type != PlanFieldType::point && f.type != PlanFieldType::points) continue;
    const std::string name(f.name);
    if (!seen.insert(f.name).second || !exercise.contains(name)) continue;
    json& value = exercise[name];
    const std::string at = field + "." + name;
    if (f.type == PlanFieldType::point) {
      if (f.position)
        framer.place(value, at);
      else
        framer.mirror_point(value);
    } else if (value.is_array()) {
      for (std::size_t i = 0; i < value.size() && !framer.error; ++i) {
        if (f.position)
          framer.place(value[i], index_field(at, i));
        else
          framer.mirror_point(value[i]);
      }
    }
    if (framer.error) return;
  }
  if (auto parts = exercise.find("parts"); parts != exercise.end() && parts->is_array()) {
    for (json& part : *parts) {
      if (!part.is_object()) continue;
      for (const PlanField& f : part_fields())
        if (f.type == PlanFieldType::point && part.contains(f.name))
          framer.mirror_point(part[std::string(f.name)]);
    }
  }
  if (auto launch = exercise.find("launch"); launch != exercise.end() && launch->is_object()) {
    for (const PlanField& f : launch_fields())
      if (f.type == PlanFieldType::point && launch->contains(f.name))
        framer.mirror_point((*launch)[std::string(f.name)]);
  }
}

std::optional<engine::PlanArm> arm_of(const json& plan) {
  const auto it = plan.find("arm");
  if (it == plan.end() || !it->is_string()) return std::nullopt;
  if (*it == "left") return engine::PlanArm::left;
  if (*it == "right") return engine::PlanArm::right;
  return std::nullopt;
}

}  // namespace

engine::Result<FramedPlan> frame_plan_json(const json& plan, const std::string& path,
                                           const PatientFrame& frame) {
  FramedPlan framed;
  framed.plan = plan;
  if (frame.workspace != nullptr) framed.reach = *frame.workspace;
  framed.calibrated = frame.calibrated;
  json& j = framed.plan;
  if (!j.is_object()) return framed;
  const auto made_for = arm_of(j);
  framed.mirrored = made_for && frame.arm != engine::PlanArm::unspecified && *made_for != frame.arm;
  if (framed.mirrored) j["arm"] = frame.arm == engine::PlanArm::left ? "left" : "right";
  auto exercises = j.find("exercises");
  if (exercises == j.end() || !exercises->is_array()) return framed;
  Framer framer(frame, framed.mirrored);
  const std::string list = path.empty() ? "exercises" : path + ".exercises";
  for (std::size_t i = 0; i < exercises->size(); ++i) {
    if ((*exercises)[i].is_object()) frame_exercise(framer, (*exercises)[i], index_field(list, i));
    if (framer.error) return *framer.error;
  }
  framed.resolved_places = framer.resolved;
  framed.warnings = std::move(framer.warnings);
  return framed;
}

engine::Result<FramedPlan> frame_plan_for_robot(const json& plan, const std::string& path,
                                                const engine::RobotConfig& robot) {
  const engine::ReachWorkspace nominal = engine::nominal_reach_workspace(robot);
  PatientFrame frame;
  frame.workspace = &nominal;
  return frame_plan_json(plan, path, frame);
}

json warnings_json(const std::vector<PlanWarning>& warnings) {
  json list = json::array();
  for (const auto& w : warnings) list.push_back({{"field", w.field}, {"message", w.message}});
  return list;
}

}  // namespace bead::server
