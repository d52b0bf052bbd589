#pragma once

#include <string>

#include "server/cli/command.hpp"

namespace bead::server {

struct AnalyzeOptions {
  std::string input_path = "-";  // a CSV t,x,y,z; "-" for standard input
  std::string format = "json";   // json | csv
};

// `bead analyze`: the metrics of one recorded movement (docs/api.md "bead analyze") on stdout;
// errors on stderr naming the line or the problem ("no movement found"), exit status 2.
int run_analyze(const AnalyzeOptions& options);

// `bead analyze --input FILE [--format json|csv]`.
Command add_analyze_command(CLI::App& bead);

}  // namespace bead::server
