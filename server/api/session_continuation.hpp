#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>

#include "engine/core/result.hpp"
#include "server/api/services.hpp"
#include "server/http/authenticator.hpp"

namespace bead::server {

// "Continue plan": a new session (created, not started) for the same patient, plan, patient
// model and pacing as session `id`, starting at the trial it ended in, so that a session
// stopped or e-stopped part-way costs only what it had left. The ended trial runs again.
// "invalid_transition" for a session that has not ended (stop it first) or ran every trial.
engine::Result<nlohmann::json> continue_session(Services& services, std::int64_t id,
                                                const Principal& actor);

}  // namespace bead::server
