// A plan fitted to its patient before it is checked on the robot (docs/api.md "Plans relative to
// the patient"): a plan made for the other arm is mirrored (y, to the patient's right, negated;
// "left" and "right" swapped), and each place given as a share of the patient's calibrated
// reach ({"reach_percent": 80, "direction": "forward-right"}) is resolved to metres against their
// workspace (engine/analysis/reach_workspace.hpp). Which fields are places is the schema's
// (PlanField::position); which are points to mirror too, its point fields.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "engine/analysis/reach_workspace.hpp"
#include "engine/core/result.hpp"
#include "engine/device/robot_config.hpp"
#include "engine/therapy/plan.hpp"

namespace bead::server {

inline constexpr double kMaxReachPercent = 150.0;
// A direction in the patient's frame: forward is toward the robot (+x), right the patient's
// right (+y), up +z; names joined by '-' add up ("forward-right").
inline constexpr std::string_view kReachDirectionNames[] = {"forward", "back", "left",
                                                            "right",   "up",   "down"};

struct PatientFrame {
  // The reach relative places are resolved against; null: the patient has none, and a plan
  // with such a place is refused saying how to calibrate (`calibrate_hint`).
  const engine::ReachWorkspace* workspace = nullptr;
  // Places beyond this reach are warned of: the patient's own calibration only.
  bool calibrated = false;
  std::string calibrate_hint;
  engine::PlanArm arm = engine::PlanArm::unspecified;  // the arm that trains
};

struct PlanWarning {
  std::string field;
  std::string message;
};

struct FramedPlan {
  nlohmann::json plan;
  std::vector<PlanWarning> warnings;
  bool mirrored = false;
  int resolved_places = 0;  // places that were given relative to the reach
  // The reach it was fitted to (none when there was none), and whether it is the patient's own.
  std::optional<engine::ReachWorkspace> reach;
  bool calibrated = false;
  bool changed() const { return mirrored || resolved_places > 0; }
};

// The plan fitted to `frame`; what is not a plan's shape is left for the plan's reader to refuse.
// Errors name the field under `path` ("plan.exercises[0].targets[1].reach_percent").
engine::Result<FramedPlan> frame_plan_json(const nlohmann::json& plan, const std::string& path,
                                           const PatientFrame& frame);

// The same for no patient: nothing mirrored, places relative to the reach resolved against the
// robot's whole reach (engine::nominal_reach_workspace), no warnings.
engine::Result<FramedPlan> frame_plan_for_robot(const nlohmann::json& plan, const std::string& path,
                                                const engine::RobotConfig& robot);

// [{"field", "message"}, ...]
nlohmann::json warnings_json(const std::vector<PlanWarning>& warnings);

}  // namespace bead::server
