#include "server/cli/movement_csv.hpp"

#include <array>
#include <charconv>
#include <cmath>
#include <string_view>
#include <vector>

#include "engine/core/number_text.hpp"
#include "server/json/value_excerpt.hpp"

namespace bead::server {
namespace {

constexpr std::size_t kMinSamples = 5;
constexpr std::size_t kMaxSamples = 10'000'000;
// Sampling intervals may differ from the first one by this share (the CSV's rounding).
constexpr double kUniformTolerance = 1e-3;
constexpr std::array<std::string_view, 4> kColumns = {"t", "x", "y", "z"};

engine::Error line_error(std::size_t line, const std::string& message) {
  return engine::Error{engine::ErrorCode::invalid_csv,
                       "line " + std::to_string(line) + ": " + message, ""};
}

std::vector<std::string_view> split(std::string_view line) {
  std::vector<std::string_view> cells;
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = line.find(',', start);
    std::string_view cell = line.substr(start, comma - start);
    while (!cell.empty() && (cell.front() == ' ' || cell.front() == '\t')) cell.remove_prefix(1);
    while (!cell.empty() && (cell.back() == ' ' || cell.back() == '\t' || cell.back() == '\r'))
      cell.remove_suffix(1);
    cells.push_back(cell);
    if (comma == std::string_view::npos) return cells;
    start = comma + 1;
  }
}

}  // namespace

engine::Result<engine::SampledPath> read_movement_csv(std::istream& in) {
  std::string text;
  std::size_t line = 0;
  if (!std::getline(in, text)) return line_error(1, "the file is empty; expected a header t,x,y,z");
  ++line;
  if (text.rfind("\xEF\xBB\xBF", 0) == 0) text.erase(0, 3);  // a UTF-8 byte order mark
  if (!text.empty() && text.back() == '\r') text.pop_back();
  const auto header = split(text);
  std::array<std::size_t, 4> column{};
  for (std::size_t c = 0; c < kColumns.size(); ++c) {
    std::size_t found = header.size();
    for (std::size_t i = 0; i < header.size(); ++i)
      if (header[i] == kColumns[c]) found = i;
    if (found == header.size()) {
      return line_error(1, "the header has no column '" + std::string(kColumns[c]) +
                               "' (expected t,x,y,z; got '" + excerpt(text) + "')");
    }
    column[c] = found;
  }

  engine::SampledPath path;
  std::vector<double> times;
  while (std::getline(in, text)) {
    ++line;
    if (text.find_first_not_of(" \t\r") == std::string::npos) continue;  // a blank line
    const auto cells = split(text);
    std::array<double, 4> v{};
    for (std::size_t c = 0; c < kColumns.size(); ++c) {
      if (column[c] >= cells.size()) {
        return line_error(line, "has " + std::to_string(cells.size()) + " cells; column '" +
                                    std::string(kColumns[c]) + "' is missing");
      }
      const std::string_view cell = cells[column[c]];
      const auto [end, ec] = std::from_chars(cell.data(), cell.data() + cell.size(), v[c]);
      if (ec != std::errc() || end != cell.data() + cell.size() || !std::isfinite(v[c])) {
        return line_error(
            line, std::string(kColumns[c]) + " is not a finite number: '" + excerpt(cell) + "'");
      }
    }
    if (!times.empty() && !(v[0] > times.back())) {
      return line_error(line, "t = " + engine::number_text(v[0]) +
                                  " s does not increase (the line before has t = " +
                                  engine::number_text(times.back()) + " s)");
    }
    if (times.size() >= 2) {
      const double dt = times[1] - times[0];
      const double step = v[0] - times.back();
      if (std::abs(step - dt) > kUniformTolerance * dt) {
        return line_error(line, "the sampling is not uniform: t steps by " +
                                    engine::number_text(step) + " s here, by " +
                                    engine::number_text(dt) + " s at the start");
      }
    }
    if (times.size() >= kMaxSamples) {
      return line_error(line, "more than " + std::to_string(kMaxSamples) + " samples");
    }
    times.push_back(v[0]);
    path.positions.emplace_back(v[1], v[2], v[3]);
  }
  if (times.size() < kMinSamples) {
    return line_error(line, "the file has " + std::to_string(times.size()) +
                                " samples; a movement needs at least " +
                                std::to_string(kMinSamples));
  }
  path.t0_s = times.front();
  // The mean interval: the rounding of individual times does not bias it.
  path.dt_s = (times.back() - times.front()) / static_cast<double>(times.size() - 1);
  return path;
}

}  // namespace bead::server
