// The printable session report (docs/api.md "Reports"): the patient and session, the plan, a
// per-trial table of the key metrics, the hand's path against the plan (top and side views) and
// its speed as inline SVG, and the safety events.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "db/store.hpp"
#include "engine/core/result.hpp"
#include "engine/device/robot_config.hpp"
#include "server/json/plan_cache.hpp"
#include "server/report/session_comparison.hpp"

namespace bead::server {

// The telemetry reduced for plotting: every stride-th sample's time, hand position and speed.
struct TelemetryDigest {
  std::int64_t samples = 0;  // all stored samples
  std::vector<double> t_s;
  std::vector<Eigen::Vector3d> hand;
  std::vector<double> speed_m_per_s;
};

// Reads a session's telemetry once, keeping about `max_points` evenly spaced samples.
engine::Result<TelemetryDigest> digest_telemetry(db::Store& store, std::int64_t session_id,
                                                 std::size_t max_points = 4000);

struct SessionReportInput {
  nlohmann::json session;  // as GET /api/sessions/{id} (stored_session_json)
  nlohmann::json patient;  // as GET /api/patients/{id}
  nlohmann::json trials;   // array, as GET /api/sessions/{id}/trials "trials"
  nlohmann::json events;   // array, as GET /api/sessions/{id}/events "events"
  TelemetryDigest telemetry;
  std::vector<std::vector<Eigen::Vector3d>> planned_paths;  // one polyline per movement
  SessionComparison comparison;                             // with the patient's previous session
};

std::string session_report_html(const SessionReportInput& input);

// Gathers the input from the database (a connection of its own) and renders the report, with
// the session's plan from `plans` (or loaded for `robot`).
engine::Result<std::string> render_session_report(const std::string& db_path,
                                                  std::int64_t session_id, PlanCache& plans);
engine::Result<std::string> render_session_report(const std::string& db_path,
                                                  std::int64_t session_id,
                                                  const engine::RobotConfig& robot);

}  // namespace bead::server
