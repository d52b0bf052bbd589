#include "server/cli/trajectory_command.hpp"

#include <charconv>
#include <iostream>
#include <vector>

#include "server/json/json_input.hpp"
#include "server/json/trajectory_json.hpp"

namespace bead::server {
namespace {

// Formats like printf's %.17g (std::to_chars general with precision 17), without locale.
// Adding +0.0 turns a negative zero (a rest on an axis that moves backwards) into 0, and changes
// no other value.
char* put_number(char* at, char* end, double value) {
  return std::to_chars(at, end, value + 0.0, std::chars_format::general, 17).ptr;
}

char* put_vector(char* at, char* end, const Eigen::Vector3d& v) {
  for (int i = 0; i < 3; ++i) {
    *at++ = ',';
    at = put_number(at, end, v[i]);
  }
  return at;
}

}  // namespace

bool write_trajectory_csv(const engine::Trajectory& trajectory, const engine::SampleTimes& times,
                          std::FILE* out) {
  static constexpr char kHeader[] = "t,x,y,z,vx,vy,vz,ax,ay,az,jx,jy,jz\n";
  if (std::fputs(kHeader, out) < 0) return false;
  // One row is at most 13 numbers of 24 characters and their separators.
  constexpr std::size_t kRow = 13 * 25 + 1;
  std::vector<char> buffer(1 << 16);
  char* at = buffer.data();
  char* const end = buffer.data() + buffer.size();
  for (std::size_t i = 0; i < times.size(); ++i) {
    if (static_cast<std::size_t>(end - at) < kRow) {
      if (std::fwrite(buffer.data(), 1, static_cast<std::size_t>(at - buffer.data()), out) !=
          static_cast<std::size_t>(at - buffer.data()))
        return false;
      at = buffer.data();
    }
    const double t = times[i];
    const engine::TrajectoryPoint p = trajectory.at(t);
    at = put_number(at, end, t);
    at = put_vector(at, end, p.position);
    at = put_vector(at, end, p.velocity);
    at = put_vector(at, end, p.acceleration);
    at = put_vector(at, end, p.jerk);
    *at++ = '\n';
  }
  const auto rest = static_cast<std::size_t>(at - buffer.data());
  return std::fwrite(buffer.data(), 1, rest, out) == rest && std::fflush(out) == 0;
}

int run_trajectory(const TrajectoryOptions& options) {
  auto fail = [](const engine::Error& e) {
    std::cerr << "bead trajectory: " << e.message
              << (e.field.empty() ? "" : " (field " + e.field + ")") << "\n";
    return 2;
  };
  auto spec = read_json_input(options.spec_path, "spec");
  if (!spec) return fail(spec.error());
  auto trajectory = trajectory_from_json(*spec, "");
  if (!trajectory) return fail(trajectory.error());
  auto times = engine::SampleTimes::make(trajectory->duration_s(), options.rate_hz, "--rate");
  if (!times) return fail(times.error());
  if (!write_trajectory_csv(*trajectory, *times, stdout)) {
    std::cerr << "bead trajectory: cannot write to standard output\n";
    return 1;
  }
  return 0;
}

Command add_trajectory_command(CLI::App& bead) {
  return make_command<TrajectoryOptions>(
      bead, "trajectory", "Sample a trajectory spec (docs/api.md) and print it as CSV on stdout",
      [](CLI::App& app, TrajectoryOptions& o) {
        app.add_option("--spec", o.spec_path, "Spec JSON file ('-' for stdin)")->required();
        app.add_option("--rate", o.rate_hz, "Samples per second")->capture_default_str();
      },
      run_trajectory);
}

}  // namespace bead::server
