#include "server/cli/analyze_command.hpp"

#include <fstream>
#include <iostream>

#include "engine/analysis/movement_metrics.hpp"
#include "server/cli/movement_csv.hpp"
#include "server/json/analysis_json.hpp"

namespace bead::server {

int run_analyze(const AnalyzeOptions& options) {
  auto fail = [](const std::string& message) {
    std::cerr << "bead analyze: " << message << "\n";
    return 2;
  };
  if (options.format != "json" && options.format != "csv")
    return fail("--format must be json or csv (got '" + options.format + "')");
  std::ifstream file;
  if (options.input_path != "-") {
    file.open(options.input_path);
    if (!file) return fail("cannot read " + options.input_path);
  }
  std::istream& in = options.input_path == "-" ? std::cin : file;
  auto path = read_movement_csv(in);
  if (!path) return fail(options.input_path + ": " + path.error().message);
  auto metrics = engine::analyze_movement(*path, engine::MovementContext{});
  if (!metrics) return fail(options.input_path + ": " + metrics.error().message);
  if (options.format == "csv") {
    std::cout << metrics_to_csv(*metrics);
  } else {
    std::cout << metrics_to_json(*metrics).dump(2) << "\n";
  }
  std::cout.flush();
  return std::cout ? 0 : 1;
}

Command add_analyze_command(CLI::App& bead) {
  return make_command<AnalyzeOptions>(
      bead, "analyze", "Movement metrics of a recorded movement (CSV t,x,y,z) as JSON or CSV",
      [](CLI::App& app, AnalyzeOptions& o) {
        app.add_option("--input", o.input_path, "CSV file ('-' for stdin)")->required();
        app.add_option("--format", o.format, "json or csv")->capture_default_str();
      },
      run_analyze);
}

}  // namespace bead::server
