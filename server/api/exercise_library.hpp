// The exercise library (docs/api.md "Exercise library"): named presets grouped by goal, each one
// exercise whose places are given relative to the patient's calibrated reach. The presets Bead
// ships (presets/shipped.json, built into the binary) are stored at start and read-only; a
// therapist's own are versioned (saving one under the same name makes its next version). Every
// function may wait for the database (the work pool calls them).
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>

#include "engine/core/result.hpp"
#include "engine/device/robot_config.hpp"
#include "server/api/shared_store.hpp"
#include "server/http/authenticator.hpp"

namespace bead::server {

std::string_view shipped_presets_text();  // presets/shipped.json (generated)

// Checks every shipped preset on `robot` and stores the versions not stored yet; an Error
// naming the preset when one does not load (the server does not start with a broken library).
engine::Status store_shipped_presets(SharedStore& store, const engine::RobotConfig& robot);

// {"goals": [{"name", "label"}], "presets": [...]}: the newest version of the shipped presets
// and of actor's own (an admin's: everyone's).
engine::Result<nlohmann::json> list_exercise_presets(SharedStore& store, const Principal& actor);
// One version; "not_found" for another therapist's.
engine::Result<nlohmann::json> get_exercise_preset(SharedStore& store, std::int64_t id,
                                                   const Principal& actor);
// {"name", "goal", "purpose", "exercise"}: checked as a plan's exercise would be, for a reach
// as wide as the robot's; the next version of actor's preset of that name.
engine::Result<nlohmann::json> save_exercise_preset(SharedStore& store, const nlohmann::json& body,
                                                    const Principal& actor,
                                                    const engine::RobotConfig& robot);
// The preset drawn from its planned paths (server/report/plan_picture.hpp), fitted to the
// patient when one is given (their reach drawn too), else to the robot's whole reach.
engine::Result<std::string> exercise_preset_picture(SharedStore& store, std::int64_t id,
                                                    std::optional<std::int64_t> patient_id,
                                                    const Principal& actor,
                                                    const engine::RobotConfig& robot);

}  // namespace bead::server
