#pragma once

#include <cstdio>
#include <string>

#include "engine/core/result.hpp"
#include "engine/trajectory/sample_times.hpp"
#include "engine/trajectory/trajectory.hpp"
#include "server/cli/command.hpp"

namespace bead::server {

struct TrajectoryOptions {
  std::string spec_path = "-";  // "-" for standard input
  double rate_hz = 100.0;
};

// Writes the samples as CSV, header t,x,y,z,vx,vy,vz,ax,ay,az,jx,jy,jz, every number in full
// double precision (%.17g). Returns false when the stream fails.
bool write_trajectory_csv(const engine::Trajectory& trajectory, const engine::SampleTimes& times,
                          std::FILE* out);

// `bead trajectory`: reads the spec, prints the CSV on stdout and nothing else; errors go to
// stderr naming the field, with exit status 2.
int run_trajectory(const TrajectoryOptions& options);

// `bead trajectory --spec FILE [--rate HZ]`.
Command add_trajectory_command(CLI::App& bead);

}  // namespace bead::server
