#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "db/store.hpp"
#include "engine/core/result.hpp"
#include "engine/device/robot_config.hpp"
#include "server/cli/command.hpp"

namespace bead::server {

struct ReanalyzeOptions {
  std::string db_path = "data/bead.db";
  std::optional<std::int64_t> session_id;  // one session; otherwise every session
  bool all = false;                        // also trials already at the current version
  std::string device_path;                 // the device file, as bead serve's; empty: the default
};

struct ReanalyzeCounts {
  int sessions = 0;
  int trials = 0;  // recomputed and stored
  int failed = 0;  // sessions that could not be reanalysed (reported on stderr)
};

// Recomputes the stored trials' metrics from their stored telemetry with the current analysis
// (engine::kAnalysisVersion): those analysed with an older version (or not at all), or every
// one with `all`. One session's telemetry is streamed block by block. Plans are laid out for
// `robot`, the device the server runs with.
engine::Result<ReanalyzeCounts> reanalyze(db::Store& store, const ReanalyzeOptions& options,
                                          const engine::RobotConfig& robot);

// `bead reanalyze --db FILE [--session N] [--all] [--device DEVICE.json]`: prints what it
// recomputed; errors on stderr, exit status 2.
int run_reanalyze(const ReanalyzeOptions& options);

// `bead reanalyze --db FILE [--session N] [--all]`.
Command add_reanalyze_command(CLI::App& bead);

}  // namespace bead::server
