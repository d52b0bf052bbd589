// JSON of the exercise library (docs/api.md "Exercise library"): the goals presets are grouped
// by, a preset as the API shows it, and a therapist's new preset read from a request.
#pragma once

#include <nlohmann/json.hpp>
#include <string_view>

#include "db/store.hpp"
#include "engine/core/result.hpp"

namespace bead::server {

struct PresetGoal {
  std::string_view name;
  std::string_view label;
};
inline constexpr PresetGoal kPresetGoals[] = {
    {"forward_reach", "Forward reach"},   {"lateral_reach", "Lateral reach"},
    {"reach_and_lift", "Reach and lift"}, {"up_and_over", "Up and over"},
    {"choose_target", "Choose a target"}, {"catch", "Catch"}};

// [{"name", "label"}, ...] in the order above.
nlohmann::json preset_goals_json();

// {"id", "key", "version", "name", "goal", "goal_label", "purpose", "shipped", "read_only",
//  "created_by_username", "created_at", "exercise", "picture"}.
nlohmann::json exercise_preset_json(const db::ExercisePresetRecord& record);

// {"name" (1..100), "goal" (one of the goals), "purpose" (up to 500), "exercise" (an object,
// checked by the caller)}; errors name the field.
engine::Result<db::NewExercisePreset> new_preset_from_json(const nlohmann::json& body);

}  // namespace bead::server
