#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "engine/core/result.hpp"
#include "engine/trajectory/sample_times.hpp"
#include "engine/trajectory/trajectory.hpp"
#include "engine/trajectory/trajectory_spec.hpp"

namespace bead::server {

// The trajectory spec JSON of docs/api.md ("Trajectory specs") to a TrajectorySpec: types,
// presence, array lengths and the fields each kind knows; `path` names the object in errors.
// Ranges and the rules between fields are Trajectory::build's (same paths).
engine::Result<engine::TrajectorySpec> trajectory_spec_from_json(const nlohmann::json& j,
                                                                 const std::string& path);
// Both steps: parse and build.
engine::Result<engine::Trajectory> trajectory_from_json(const nlohmann::json& j,
                                                        const std::string& path);

engine::Result<engine::TimeMapSpec> time_map_from_json(const nlohmann::json& j,
                                                       const std::string& path);
nlohmann::json time_map_to_json(const engine::TimeMapSpec& map);

// The body of POST /api/trajectories/preview: samples as parallel arrays plus the summary.
nlohmann::json trajectory_preview_json(const engine::Trajectory& trajectory,
                                       const engine::SampleTimes& times);

}  // namespace bead::server
