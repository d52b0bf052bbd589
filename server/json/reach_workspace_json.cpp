#include "server/json/reach_workspace_json.hpp"

#include <cmath>
#include <numbers>

#include "server/json/json_reader.hpp"

namespace bead::server {
using nlohmann::json;

json workspace_to_json(const engine::ReachWorkspace& w) {
  json axes = json::array();
  for (int i = 0; i < 3; ++i) axes.push_back(point_to_json(w.axes.col(i)));
  const auto reach = [&](const Eigen::Vector3d& d) { return w.reach_along(d); };
  return {{"centre", point_to_json(w.centre)},
          {"axes", std::move(axes)},
          {"semi_axes_m", point_to_json(w.semi_axes_m)},
          {"reach_m",
           {{"forward", reach(Eigen::Vector3d::UnitX())},
            {"back", reach(-Eigen::Vector3d::UnitX())},
            {"left", reach(-Eigen::Vector3d::UnitY())},
            {"right", reach(Eigen::Vector3d::UnitY())},
            {"up", reach(Eigen::Vector3d::UnitZ())},
            {"down", reach(-Eigen::Vector3d::UnitZ())}}}};
}

std::optional<engine::ReachWorkspace> workspace_from_json(const json& j) {
  if (!j.is_object() || !j.contains("centre") || !j.contains("axes") ||
      !j.contains("semi_axes_m") || !j.at("axes").is_array() || j.at("axes").size() != 3)
    return std::nullopt;
  engine::ReachWorkspace w;
  const auto centre = point_from_json(j.at("centre"));
  const auto semi = point_from_json(j.at("semi_axes_m"));
  if (!centre || !semi || !(semi->minCoeff() > 0.0)) return std::nullopt;
  w.centre = *centre;
  w.semi_axes_m = *semi;
  for (int i = 0; i < 3; ++i) {
    const auto axis = point_from_json(j.at("axes")[static_cast<std::size_t>(i)]);
    if (!axis) return std::nullopt;
    w.axes.col(i) = *axis;
  }
  return w;
}

json reach_calibration_json(const db::ReachCalibrationRecord& c) {
  json workspace = json::parse(c.workspace_json, nullptr, false);
  json points = json::parse(c.points_json, nullptr, false);
  return {{"id", c.id},
          {"patient_id", c.patient_id},
          {"created_at", c.created_at},
          {"recorded_by", c.recorded_by ? json(*c.recorded_by) : json(nullptr)},
          {"recorded_by_username",
           c.recorded_by_username ? json(*c.recorded_by_username) : json(nullptr)},
          {"session_id", c.session_id ? json(*c.session_id) : json(nullptr)},
          {"source", c.session_id ? "session" : "points"},
          {"notes", c.notes},
          {"point_count", c.point_count},
          {"workspace", workspace.is_discarded() ? json(nullptr) : std::move(workspace)},
          {"points", points.is_discarded() ? json::array() : std::move(points)}};
}

json calibration_plan_json(const engine::RobotConfig& robot) {
  const engine::ReachWorkspace edge = engine::nominal_reach_workspace(robot);
  // To the micrometre, so a coordinate of 0 reads 0 (not the rounding of a cosine).
  const auto point_to_json = [](const Eigen::Vector3d& p) {
    return server::point_to_json(((p * 1e6).array().round() / 1e6).matrix());
  };
  json targets = json::array();
  constexpr int kAround = 8;
  for (int i = 0; i < kAround; ++i) {
    const double a = 2.0 * std::numbers::pi * i / kAround;
    const Eigen::Vector3d d(std::cos(a), std::sin(a), 0.0);
    targets.push_back(point_to_json(edge.centre + edge.reach_along(d) * d));
  }
  for (const double up : {1.0, -1.0}) {
    const Eigen::Vector3d d(0.0, 0.0, up);
    targets.push_back(point_to_json(edge.centre + edge.reach_along(d) * d));
  }
  return {{"exercises", json::array({{{"kind", "point_to_point"},
                                      {"mode", "active"},
                                      {"start", point_to_json(edge.centre)},
                                      {"targets", std::move(targets)},
                                      {"return_to_start", true},
                                      {"duration_s", 2.0},
                                      {"rest_s", 0.5},
                                      {"movement_timeout_s", 3.5},
                                      {"assistance", 0.0}}})}};
}

}  // namespace bead::server
