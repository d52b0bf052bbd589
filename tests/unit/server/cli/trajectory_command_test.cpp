#include "server/cli/trajectory_command.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "server/json/trajectory_json.hpp"

namespace bead::server {
namespace {

using nlohmann::json;

constexpr const char* kHeader = "t,x,y,z,vx,vy,vz,ax,ay,az,jx,jy,jz";

struct FileCloser {
  void operator()(std::FILE* f) const {
    if (f) std::fclose(f);
  }
};
using File = std::unique_ptr<std::FILE, FileCloser>;

// A temporary file name of this process, so that parallel runs do not share it.
std::filesystem::path temp_path(const std::string& name) {
  return std::filesystem::temp_directory_path() /
         ("bead_" + std::to_string(::getpid()) + "_" + name);
}

std::string read_all(std::FILE* f) {
  std::rewind(f);
  std::string text;
  char buffer[4096];
  std::size_t n = 0;
  while ((n = std::fread(buffer, 1, sizeof buffer, f)) > 0) text.append(buffer, n);
  return text;
}

std::vector<std::string> split(const std::string& text, char separator) {
  std::vector<std::string> parts;
  std::string part;
  std::istringstream in(text);
  while (std::getline(in, part, separator)) parts.push_back(part);
  if (!text.empty() && text.back() == separator) parts.emplace_back();
  return parts;
}

// run_trajectory with its standard output and error captured.
struct CommandRun {
  int status = 0;
  std::string out;
  std::string err;
};

CommandRun run_captured(const std::string& spec_path, double rate_hz) {
  TrajectoryOptions options;
  options.spec_path = spec_path;
  options.rate_hz = rate_hz;
  ::testing::internal::CaptureStdout();
  ::testing::internal::CaptureStderr();
  CommandRun run;
  run.status = run_trajectory(options);
  run.out = ::testing::internal::GetCapturedStdout();
  run.err = ::testing::internal::GetCapturedStderr();
  return run;
}

// The whole field must be a number: strtod consumes all of it.
double parse_number(const std::string& field) {
  EXPECT_FALSE(field.empty());
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(field.c_str(), &end);
  EXPECT_EQ(end, field.c_str() + field.size()) << "not a number: \"" << field << "\"";
  EXPECT_EQ(errno, 0) << field;
  return v;
}

engine::Trajectory trajectory_of(const std::string& text) {
  auto t = trajectory_from_json(json::parse(text), "");
  EXPECT_TRUE(t.ok()) << (t.ok() ? "" : t.error().message);
  return t.ok() ? *t : engine::Trajectory{};
}

engine::SampleTimes times_of(double duration_s, double rate_hz) {
  auto times = engine::SampleTimes::make(duration_s, rate_hz, "rate_hz");
  EXPECT_TRUE(times.ok());
  return times.ok() ? *times : *engine::SampleTimes::make(1.0, 1.0, "rate_hz");
}

// Writes the CSV to a temporary file and checks it row by row against trajectory.at(t).
void expect_csv_round_trips(const engine::Trajectory& trajectory, double rate_hz) {
  const engine::SampleTimes times = times_of(trajectory.duration_s(), rate_hz);
  File f(std::tmpfile());
  ASSERT_TRUE(f != nullptr);
  ASSERT_TRUE(write_trajectory_csv(trajectory, times, f.get()));
  const std::string text = read_all(f.get());
  ASSERT_FALSE(text.empty());
  EXPECT_EQ(text.back(), '\n');
  const std::vector<std::string> lines = split(text, '\n');
  // The last element is the empty string after the final newline.
  ASSERT_EQ(lines.size(), times.size() + 2);
  EXPECT_EQ(lines.back(), "");
  EXPECT_EQ(lines[0], kHeader);
  for (std::size_t i = 0; i < times.size(); ++i) {
    const std::string& line = lines[i + 1];
    const std::vector<std::string> cells = split(line, ',');
    ASSERT_EQ(cells.size(), 13u) << "row " << i << ": " << line;
    const double t = parse_number(cells[0]);
    ASSERT_EQ(t, times[i]) << "row " << i << ": " << line;
    const engine::TrajectoryPoint p = trajectory.at(t);
    const Eigen::Vector3d* vectors[] = {&p.position, &p.velocity, &p.acceleration, &p.jerk};
    for (int v = 0; v < 4; ++v) {
      for (int axis = 0; axis < 3; ++axis) {
        const std::size_t cell = static_cast<std::size_t>(1 + 3 * v + axis);
        ASSERT_EQ(parse_number(cells[cell]), (*vectors[v])[axis])
            << "row " << i << " column " << split(kHeader, ',')[cell] << ": " << line;
      }
    }
  }
  const std::vector<std::string> first = split(lines[1], ',');
  const std::vector<std::string> last = split(lines[times.size()], ',');
  EXPECT_EQ(parse_number(first[0]), 0.0);
  EXPECT_EQ(parse_number(last[0]), trajectory.duration_s());
}

TEST(TrajectoryCsv, MinJerkRowsMatchTheTrajectoryExactly) {
  const engine::Trajectory t = trajectory_of(
      R"({"kind": "min_jerk", "from": [0.05, -0.1, 0.02], "to": [-0.12, 0.15, 0.1],
          "duration_s": 1.3})");
  expect_csv_round_trips(t, 100.0);
}

TEST(TrajectoryCsv, HeaderAndRowCount) {
  const engine::Trajectory t = trajectory_of(
      R"({"kind": "min_jerk", "from": [0, 0, 0], "to": [0.1, 0, 0], "duration_s": 1})");
  File f(std::tmpfile());
  ASSERT_TRUE(f != nullptr);
  ASSERT_TRUE(write_trajectory_csv(t, times_of(1.0, 100.0), f.get()));
  const std::vector<std::string> lines = split(read_all(f.get()), '\n');
  ASSERT_EQ(lines.size(), 103u);  // header, 101 rows, the empty rest after the last newline
  EXPECT_EQ(lines[0], "t,x,y,z,vx,vy,vz,ax,ay,az,jx,jy,jz");
  EXPECT_EQ(lines[1].substr(0, 2), "0,");
  EXPECT_EQ(lines[101].substr(0, 2), "1,");
  // At rest at both ends, exactly where it was asked to be.
  EXPECT_EQ(split(lines[1], ',')[1], "0");
  EXPECT_EQ(split(lines[101], ',')[1], "0.10000000000000001");  // 0.1 to 17 digits
  EXPECT_EQ(parse_number(split(lines[101], ',')[4]), 0.0);
}

TEST(TrajectoryCsv, EveryKindRoundTripsAtFullPrecision) {
  // Irrational-looking values in every column, negative ones, and an end off the grid.
  expect_csv_round_trips(trajectory_of(R"({"kind": "quintic", "from": {"p": [0.01, 0.02, -0.03],
          "v": [0.3, -0.1, 0.05], "a": [1, 0, -2]}, "to": {"p": [-0.2, 0.1, 0.07],
          "v": [0, 0.2, 0]}, "duration_s": 0.77})"),
                         30.0);
  expect_csv_round_trips(
      trajectory_of(R"({"kind": "up_and_over", "from": [0, 0, 0.01], "to": [0.2, -0.1, 0.01],
          "duration_s": 1.05, "height_m": 0.05, "mid_velocity_ratio": 1.01,
          "time_map": {"kind": "quadratic", "b_per_s": 0.3}})"),
      10.0);
  expect_csv_round_trips(trajectory_of(R"({"kind": "superposition", "components": [
          {"kind": "min_jerk", "from": [0, 0, 0], "to": [0.1, 0, 0], "duration_s": 1},
          {"kind": "tau7", "from": [0, 0, 0], "to": [0, 0.1, 0.03], "duration_s": 0.7,
           "start_s": 0.45, "mid_velocity_ratio": 0.9}]})"),
                         7.0);
}

TEST(TrajectoryCsv, LongOutputSpansManyBuffers) {
  // 20,001 rows of about 300 characters: well past the writer's 64 KiB buffer.
  const engine::Trajectory t = trajectory_of(
      R"({"kind": "tau7", "from": [0.05, -0.1, 0.02], "to": [-0.12, 0.15, 0.1],
          "duration_s": 2, "mid_velocity_ratio": 1.0})");
  expect_csv_round_trips(t, 10000.0);
}

TEST(TrajectoryCsv, AFailedStreamIsReported) {
  const engine::Trajectory t = trajectory_of(
      R"({"kind": "min_jerk", "from": [0, 0, 0], "to": [0.1, 0, 0], "duration_s": 1})");
  // A stream opened for reading cannot be written.
  const auto path = temp_path("trajectory_csv_readonly.txt");
  { std::ofstream(path) << "x"; }
  File read_only(std::fopen(path.c_str(), "r"));
  ASSERT_TRUE(read_only != nullptr);
  EXPECT_FALSE(write_trajectory_csv(t, times_of(1.0, 100.0), read_only.get()));
  read_only.reset();
  std::filesystem::remove(path);

  // A full device: the writes fail when they reach it.
  File full(std::fopen("/dev/full", "w"));
  if (!full) GTEST_SKIP() << "no /dev/full here";
  EXPECT_FALSE(write_trajectory_csv(t, times_of(1.0, 1000.0), full.get()));
}

TEST(TrajectoryCommand, ReadsASpecFileAndPrintsOnlyTheCsv) {
  const auto path = temp_path("trajectory_command_spec.json");
  {
    std::ofstream(path)
        << R"({"kind": "min_jerk", "from": [0, 0, 0], "to": [0.1, 0, 0], "duration_s": 0.5})";
  }
  const auto [status, out, err] = run_captured(path.string(), 20.0);
  std::filesystem::remove(path);
  EXPECT_EQ(status, 0) << err;
  EXPECT_EQ(err, "");
  const std::vector<std::string> lines = split(out, '\n');
  ASSERT_EQ(lines.size(), 13u) << out;  // header, 11 rows, the empty rest
  EXPECT_EQ(lines[0], kHeader);
  EXPECT_EQ(lines[11].substr(0, 4), "0.5,");
}

TEST(TrajectoryCommand, ErrorsGoToStderrWithStatus2) {
  const auto path = temp_path("trajectory_command_bad.json");
  {
    std::ofstream(path) << R"({"kind": "min_jerk", "from": [0, 0, 0], "to": [0.1, 0, 0],
        "duration_s": 2, "time_map": {"kind": "quadratic", "b_per_s": 5}})";
  }
  struct Case {
    std::string spec_path;
    double rate_hz;
    std::string expect_in_stderr;
  };
  const Case cases[] = {
      {path.string(), 100.0, "time_map.b_per_s: 5 is outside [0, 2]"},
      {temp_path("no_such_spec.json").string(), 100.0, "cannot read the spec"},
      {path.string(), -1.0, "time_map.b_per_s"},  // the spec is checked before the rate
  };
  for (const Case& c : cases) {
    const auto [status, out, err] = run_captured(c.spec_path, c.rate_hz);
    EXPECT_EQ(status, 2) << c.spec_path;
    EXPECT_EQ(out, "") << c.spec_path;
    EXPECT_NE(err.find(c.expect_in_stderr), std::string::npos) << err;
  }

  // A good spec with a bad rate names --rate.
  {
    std::ofstream(path)
        << R"({"kind": "min_jerk", "from": [0, 0, 0], "to": [0.1, 0, 0], "duration_s": 1})";
  }
  const auto [status, out, err] = run_captured(path.string(), 0.0);
  std::filesystem::remove(path);
  EXPECT_EQ(status, 2);
  EXPECT_EQ(out, "");
  EXPECT_NE(err.find("--rate"), std::string::npos) << err;
}

}  // namespace
}  // namespace bead::server
