#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "engine/core/result.hpp"
#include "engine/therapy/session.hpp"

namespace bead::server {

struct SimulateOptions {
  std::string plan_path;
  std::string patient_path;
  std::string out_path = "-";  // "-" for stdout
  double control_rate_hz = 1000.0;
};

// Runs a whole session in fast pacing on this thread, with no server and no database, and
// returns the result document: the final state and, per trial, movement time and RMS distance
// between hand and bead.
engine::Result<nlohmann::json> simulate_session(const nlohmann::json& plan,
                                                const nlohmann::json& patient_model,
                                                engine::SessionConfig config);
int run_simulate(const SimulateOptions& options);

}  // namespace bead::server
