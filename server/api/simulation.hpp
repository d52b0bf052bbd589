#pragma once

#include <nlohmann/json.hpp>

#include "engine/core/result.hpp"
#include "engine/therapy/session.hpp"

namespace bead::server {

// Runs a whole session in fast pacing on this thread, with no server and no database, and
// returns the result document of `bead simulate` (docs/api.md): the final state, the device,
// plan and patient model it ran, and each trial with its metrics, and the events.
engine::Result<nlohmann::json> simulate_session(const nlohmann::json& plan,
                                                const nlohmann::json& patient_model,
                                                engine::SessionConfig config);

}  // namespace bead::server
