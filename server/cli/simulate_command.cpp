#include "server/cli/simulate_command.hpp"

#include <chrono>
#include <fstream>
#include <iostream>

#include "server/api/simulation.hpp"
#include "server/http/http_types.hpp"
#include "server/json/analysis_json.hpp"
#include "server/json/device_config_json.hpp"
#include "server/json/json_input.hpp"
#include "server/json/plan_json.hpp"
#include "server/json/telemetry_frames.hpp"
#include "server/report/telemetry_rows.hpp"

namespace bead::server {

using nlohmann::json;

int run_simulate(const SimulateOptions& options) {
  auto plan = read_json_input(options.plan_path, "plan");
  if (!plan) {
    std::cerr << "bead simulate: " << plan.error().message << "\n";
    return 2;
  }
  json patient = json::object();
  if (!options.patient_path.empty()) {
    auto p = read_json_input(options.patient_path, "patient");
    if (!p) {
      std::cerr << "bead simulate: " << p.error().message << "\n";
      return 2;
    }
    patient = *p;
  }
  // A plan file may hold the plan itself or a whole session request {"plan": ...}.
  const bool request = plan->contains("plan");
  const json& plan_body = request ? (*plan)["plan"] : *plan;
  if (options.patient_path.empty() && request && plan->contains("patient_model"))
    patient = (*plan)["patient_model"];
  engine::SessionConfig config;
  if (auto device = read_device_config(options.device_path, config); !device) {
    std::cerr << "bead simulate: " << device.error().message << "\n";
    return 2;
  }
  if (options.control_rate_hz) config.control_rate_hz = *options.control_rate_hz;
  // Every sample, as the server's telemetry CSV (docs/api.md "Exports"), written as it comes.
  std::ofstream telemetry;
  std::string rows;
  if (!options.telemetry_path.empty()) {
    telemetry.open(options.telemetry_path, std::ios::binary | std::ios::trunc);
    if (!telemetry) {
      std::cerr << "bead simulate: cannot write the telemetry to " << options.telemetry_path
                << "\n";
      return 2;
    }
    rows = telemetry_csv_header();
  }
  constexpr std::size_t kFlushBytes = 1 << 20;
  const auto on_sample = [&](const engine::Sample& s) {
    append_telemetry_csv_row(rows, s);
    if (rows.size() >= kFlushBytes) {
      telemetry << rows;
      rows.clear();
    }
  };
  auto result = simulate_session(plan_body, patient, config,
                                 options.telemetry_path.empty()
                                     ? std::function<void(const engine::Sample&)>{}
                                     : std::function<void(const engine::Sample&)>(on_sample));
  if (telemetry.is_open()) {
    telemetry << rows;
    telemetry.close();
    if (!telemetry) {
      std::cerr << "bead simulate: cannot write the telemetry to " << options.telemetry_path
                << "\n";
      return 2;
    }
  }
  if (!result) {
    const auto& e = result.error();
    std::cerr << "bead simulate: " << e.message
              << (e.field.empty() ? "" : " (field " + e.field + ")") << "\n";
    return 2;
  }
  const std::string text = result->dump(2) + "\n";
  if (options.out_path.empty() || options.out_path == "-") {
    std::cout << text;
  } else {
    std::ofstream out(options.out_path);
    out << text;
    if (!out) {
      std::cerr << "bead simulate: cannot write " << options.out_path << "\n";
      return 2;
    }
  }
  return 0;
}

Command add_simulate_command(CLI::App& bead) {
  return make_command<SimulateOptions>(
      bead, "simulate", "Run a session plan headless in fast pacing and write the result as JSON",
      [](CLI::App& app, SimulateOptions& o) {
        app.add_option("--plan", o.plan_path, "Plan JSON file ({\"exercises\": [...]})")
            ->required();
        app.add_option("--patient", o.patient_path,
                       "Patient model JSON file (default: limp arm, seed 0)");
        app.add_option("--out", o.out_path, "Result JSON file ('-' for stdout)")
            ->capture_default_str();
        app.add_option("--rate", o.control_rate_hz, "Control rate in Hz (default 1000)")
            ->check(CLI::Range(100.0, 2500.0));
        app.add_option("--device", o.device_path,
                       "Device JSON file: virtual mass, caps, arm (docs/api.md \"Device\")");
        app.add_option("--telemetry", o.telemetry_path,
                       "Also write every sample to this CSV file (the columns of the server's "
                       "telemetry CSV)");
      },
      run_simulate);
}

}  // namespace bead::server
