#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "engine/core/result.hpp"
#include "engine/therapy/session.hpp"
#include "server/cli/command.hpp"

namespace bead::server {

struct SimulateOptions {
  std::string plan_path;
  std::string patient_path;
  std::string out_path = "-";             // "-" for stdout
  std::optional<double> control_rate_hz;  // overrides the device file's
  std::string device_path;                // empty: the default device
};

// Runs a whole session in fast pacing on this thread, with no server and no database, and
// returns the result document: the final state and, per trial, movement time and RMS distance
// between hand and bead.
engine::Result<nlohmann::json> simulate_session(const nlohmann::json& plan,
                                                const nlohmann::json& patient_model,
                                                engine::SessionConfig config);
int run_simulate(const SimulateOptions& options);

// `bead simulate --plan FILE [--patient FILE] [--out FILE] [--rate HZ] [--device FILE]`.
Command add_simulate_command(CLI::App& bead);

}  // namespace bead::server
