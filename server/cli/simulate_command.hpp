#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "server/cli/command.hpp"

namespace bead::server {

struct SimulateOptions {
  std::string plan_path;
  std::string patient_path;
  std::string out_path = "-";             // "-" for stdout
  std::optional<double> control_rate_hz;  // overrides the device file's
  std::string device_path;                // empty: the default device
  std::string telemetry_path;             // empty: none; every sample as CSV
};

int run_simulate(const SimulateOptions& options);

// `bead simulate --plan FILE [--patient FILE] [--out FILE] [--rate HZ] [--device FILE]
//  [--telemetry FILE.csv]`.
Command add_simulate_command(CLI::App& bead);

}  // namespace bead::server
