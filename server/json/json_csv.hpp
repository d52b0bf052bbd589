// JSON values as CSV cells, for the CSV forms of metrics, trials and events.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace bead::server {

// A column name and its cell.
using CsvCell = std::pair<std::string, std::string>;

// One cell per leaf of `value`: nested objects flattened with '_' (`pmv_time_s`), arrays as
// "x;y;z", null and non-finite numbers empty, numbers in their shortest exact form, strings
// as they are (quoted by csv_field when written).
void flatten_json(const std::string& prefix, const nlohmann::json& value,
                  std::vector<CsvCell>& cells);

// `text` as a CSV field: quoted, with quotes doubled, when it holds a comma, a quote or a line
// break (RFC 4180).
std::string csv_field(std::string_view text);

// Appends `v` in the shortest form that reads back to the same double; non-finite: nothing.
void append_number(std::string& out, double v);

}  // namespace bead::server
