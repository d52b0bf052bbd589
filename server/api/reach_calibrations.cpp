#include "server/api/reach_calibrations.hpp"

#include <optional>
#include <vector>

#include "engine/analysis/reach_workspace.hpp"
#include "engine/therapy/session_state.hpp"
#include "server/http/http_types.hpp"
#include "server/json/json_reader.hpp"
#include "server/json/reach_workspace_json.hpp"

namespace bead::server {
namespace {

using engine::Error;
using engine::Result;
using nlohmann::json;

// One point per this much session time is fitted (the hand moves a few mm in it).
constexpr double kPointIntervalS = 0.05;
constexpr std::size_t kMaxGivenPoints = 20000;

Result<std::vector<Eigen::Vector3d>> points_of_session(db::Store& store, std::int64_t patient_id,
                                                       std::int64_t session_id) {
  auto session = store.get_session(session_id);
  if (!session || session->patient_id != patient_id) {
    if (!session && session.error().code != engine::ErrorCode::not_found) return session.error();
    return Error{engine::ErrorCode::not_found,
                 "session " + std::to_string(session_id) + " does not exist for patient " +
                     std::to_string(patient_id),
                 "session_id"};
  }
  if (!engine::is_terminal(session->state)) {
    return Error{engine::ErrorCode::conflict,
                 "session " + std::to_string(session_id) + " is " +
                     std::string(engine::to_string(session->state)) +
                     "; calibrate from it once it has ended",
                 "session_id"};
  }
  std::vector<Eigen::Vector3d> points;
  double next_s = 0.0;
  auto visited = store.for_each_sample(session_id, [&](const engine::Sample& s) {
    if (s.t_s + 1e-9 < next_s) return;
    points.push_back(s.hand_position);
    next_s = s.t_s + kPointIntervalS;
  });
  if (!visited) return visited.error();
  return points;
}

Result<std::vector<Eigen::Vector3d>> given_points(const json& body) {
  const json& list = body.at("points");
  if (!list.is_array() || list.size() > kMaxGivenPoints) {
    return Error{engine::ErrorCode::invalid_field,
                 "must be a list of at most " + std::to_string(kMaxGivenPoints) +
                     " points [x, y, z] in metres",
                 "points"};
  }
  std::vector<Eigen::Vector3d> points;
  for (std::size_t i = 0; i < list.size(); ++i) {
    auto p = point_from_json(list[i]);
    if (!p) {
      return Error{engine::ErrorCode::invalid_field, "must be [x, y, z] in metres",
                   index_field("points", i)};
    }
    points.push_back(*p);
  }
  return points;
}

json kept_points(const std::vector<Eigen::Vector3d>& points) {
  const std::size_t step = points.size() / kMaxKeptCalibrationPoints + 1;
  json kept = json::array();
  for (std::size_t i = 0; i < points.size(); i += step) kept.push_back(point_to_json(points[i]));
  return kept;
}

}  // namespace

Result<json> add_reach_calibration(SharedStore& store, std::int64_t patient_id, const json& body,
                                   const Principal& actor, const engine::RobotConfig& robot) {
  JsonReader r(body, "");
  r.only({"session_id", "points", "notes"});
  std::optional<std::int64_t> session_id;
  if (r.has("session_id")) session_id = r.integer("session_id", std::nullopt, 1, (1LL << 62));
  const std::string notes = r.string("notes", "", 2000, false);
  if (!r.ok()) return *r.error();
  if (session_id.has_value() == r.has("points")) {
    return Error{session_id ? engine::ErrorCode::invalid_field : engine::ErrorCode::missing_field,
                 session_id ? "give either session_id or points, not both"
                            : "give the session_id of a calibration session the patient did, "
                              "or the points their hand reached",
                 "session_id"};
  }
  auto points =
      session_id
          ? store.with([&](db::Store& s) { return points_of_session(s, patient_id, *session_id); })
          : given_points(body);
  if (!points) return points.error();
  auto workspace = engine::fit_reach_workspace(*points, robot);
  if (!workspace) {
    Error e = workspace.error();
    if (session_id) e.field = "session_id";
    if (session_id) e.message = "session " + std::to_string(*session_id) + ": " + e.message;
    return e;
  }
  db::NewReachCalibration n;
  n.patient_id = patient_id;
  n.session_id = session_id;
  n.workspace_json = dump_json(workspace_to_json(*workspace));
  n.points_json = dump_json(kept_points(*points));
  n.point_count = static_cast<std::int64_t>(points->size());
  n.notes = notes;
  if (actor.user_id > 0) n.recorded_by = actor.user_id;
  auto record = store.with([&](db::Store& s) { return s.add_reach_calibration(n); });
  if (!record) return record.error();
  return reach_calibration_json(*record);
}

Result<json> list_reach_calibrations(SharedStore& store, std::int64_t patient_id) {
  auto records = store.with([&](db::Store& s) { return s.list_reach_calibrations(patient_id); });
  if (!records) return records.error();
  json list = json::array();
  for (const auto& c : *records) list.push_back(reach_calibration_json(c));
  json latest = list.empty() ? json(nullptr) : list.back();
  return json{{"calibrations", std::move(list)}, {"latest", std::move(latest)}};
}

Result<FramedPlan> frame_plan_for_patient(SharedStore& store, std::int64_t patient_id,
                                          const json& plan, const std::string& path) {
  struct Found {
    std::string side;
    std::optional<db::ReachCalibrationRecord> calibration;
  };
  auto found = store.with([&](db::Store& s) -> Result<Found> {
    auto patient = s.get_patient(patient_id);
    if (!patient) return Error{patient.error().code, patient.error().message, "patient_id"};
    auto latest = s.latest_reach_calibration(patient_id);
    if (!latest) return latest.error();
    return Found{patient->affected_side, std::move(*latest)};
  });
  if (!found) return found.error();
  std::optional<engine::ReachWorkspace> workspace;
  if (found->calibration)
    workspace =
        workspace_from_json(json::parse(found->calibration->workspace_json, nullptr, false));
  PatientFrame frame;
  frame.workspace = workspace ? &*workspace : nullptr;
  frame.calibrated = workspace.has_value();
  frame.calibrate_hint = "patient " + std::to_string(patient_id) +
                         " has no reach calibration yet: calibrate their reach first (POST "
                         "/api/patients/" +
                         std::to_string(patient_id) +
                         "/calibrations), or give this place in metres";
  if (found->side == "left") frame.arm = engine::PlanArm::left;
  if (found->side == "right") frame.arm = engine::PlanArm::right;
  return frame_plan_json(plan, path, frame);
}

json fitted_json(const FramedPlan& framed) {
  return {{"mirrored", framed.mirrored},
          {"resolved_places", framed.resolved_places},
          {"calibrated", framed.calibrated},
          {"reach", framed.reach ? workspace_to_json(*framed.reach) : json(nullptr)},
          {"warnings", warnings_json(framed.warnings)}};
}

}  // namespace bead::server
