#pragma once

#include <functional>
#include <nlohmann/json.hpp>

#include "engine/core/result.hpp"
#include "engine/therapy/session.hpp"

namespace bead::server {

// Runs a whole session in fast pacing on this thread, with no server and no database, and
// returns the result document of `bead simulate` (docs/api.md): the final state, the device,
// plan and patient model it ran, and each trial with its metrics, and the events. `on_sample`,
// when given, sees every sample in order (`bead simulate --telemetry`).
engine::Result<nlohmann::json> simulate_session(
    const nlohmann::json& plan, const nlohmann::json& patient_model, engine::SessionConfig config,
    const std::function<void(const engine::Sample&)>& on_sample = {});

}  // namespace bead::server
