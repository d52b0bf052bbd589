#include "server/json/json_csv.hpp"

#include <charconv>
#include <cmath>

namespace bead::server {

void append_number(std::string& out, double v) {
  if (!std::isfinite(v)) return;
  char buffer[32];
  const auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, v);
  out.append(buffer, ec == std::errc() ? end : buffer);
}

void flatten_json(const std::string& prefix, const nlohmann::json& value,
                  std::vector<CsvCell>& cells) {
  if (value.is_object()) {
    for (auto it = value.begin(); it != value.end(); ++it)
      flatten_json(prefix + it.key() + "_", it.value(), cells);
    return;
  }
  std::string cell;
  if (value.is_array()) {
    for (const auto& v : value) {
      if (!cell.empty()) cell += ';';
      if (v.is_number_float()) {
        append_number(cell, v.get<double>());
      } else {
        cell += v.is_string() ? v.get<std::string>() : v.dump();
      }
    }
  } else if (value.is_number_float()) {
    append_number(cell, value.get<double>());
  } else if (value.is_string()) {
    cell = value.get<std::string>();
  } else if (!value.is_null()) {
    cell = value.dump();
  }
  cells.emplace_back(prefix.substr(0, prefix.empty() ? 0 : prefix.size() - 1), std::move(cell));
}

std::string csv_field(std::string_view text) {
  if (text.find_first_of(",\"\r\n") == std::string_view::npos) return std::string(text);
  std::string out = "\"";
  for (const char c : text) {
    if (c == '"') out += '"';
    out += c;
  }
  out += '"';
  return out;
}

}  // namespace bead::server
