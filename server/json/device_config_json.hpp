#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "engine/core/result.hpp"
#include "engine/therapy/session.hpp"

namespace bead::server {

// The simulated device and arm a server or a simulation runs with (docs/api.md "Device"):
// `bead serve --device FILE`, `bead simulate --device FILE`, `bead reanalyze --device FILE`,
// `bead export --device FILE`. Strict: unknown fields and values out of range (a negative
// mass, a force cap above what therapy asks, engine::kMaxTherapyForceCapN; a breakaway
// threshold above the force cap; a control rate above 2.5 kHz) are Errors naming the field
// under `path`. Fields not given keep their value in `config`.
engine::Status device_config_from_json(const nlohmann::json& j, const std::string& path,
                                       engine::SessionConfig& config);
nlohmann::json device_config_to_json(const engine::SessionConfig& config);

// Reads FILE (or "-" for stdin) into `config`; an empty path changes nothing.
engine::Status read_device_config(const std::string& file, engine::SessionConfig& config);

}  // namespace bead::server
