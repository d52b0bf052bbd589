// POST /api/plans/preview (docs/api.md "Plan preview"): a session plan checked exactly as
// POST /api/sessions checks it, laid out as its movements (engine::MovementSchedule) with each
// planned path sampled for the dashboard to draw, and the robot's workspace to draw it in.
#pragma once

#include <cstddef>
#include <nlohmann/json.hpp>

#include "engine/core/result.hpp"
#include "engine/device/robot_config.hpp"
#include "engine/therapy/loaded_plan.hpp"
#include "engine/therapy/plan.hpp"
#include "engine/trajectory/sample_times.hpp"
#include "engine/trajectory/trajectory.hpp"

namespace bead::server {

// A browser draws the preview: at most this many samples over every path and ball flight.
constexpr std::size_t kMaxPlanPreviewSamples = 100'000;
constexpr double kDefaultPlanPreviewRateHz = 50.0;

// The body {"plan": {...}, "rate_hz": 1..200 (50)}; errors name the field ("plan.exercises[0]
// .targets[1]", "rate_hz").
engine::Result<nlohmann::json> plan_preview(const nlohmann::json& body,
                                            const engine::RobotConfig& robot);

// The preview of a plan that load_plan_json accepted, sampled at rate_hz; an Error on rate_hz
// when it would take more than max_samples samples.
engine::Result<nlohmann::json> plan_preview_json(const engine::LoadedPlan& plan,
                                                 const engine::RobotConfig& robot, double rate_hz,
                                                 std::size_t max_samples = kMaxPlanPreviewSamples);
// The same for a plan that plan_from_json accepted, expanding it.
engine::Result<nlohmann::json> plan_preview_json(const engine::Plan& plan,
                                                 const engine::RobotConfig& robot, double rate_hz,
                                                 std::size_t max_samples = kMaxPlanPreviewSamples);

// {"t": [...], "position": [[x, y, z], ...], "speed": [...]} of `path` at `times`, each t shifted
// by t_offset_s (e.g. to session time).
nlohmann::json path_samples_json(const engine::Trajectory& path, const engine::SampleTimes& times,
                                 double t_offset_s = 0.0);

}  // namespace bead::server
