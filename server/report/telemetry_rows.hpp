// Telemetry samples as rows of text, one per control tick, for the CSV and JSON exports
// (docs/api.md "Exports"). Numbers are written in the shortest form that reads back to the same
// double, so the same session gives the same bytes and a reader gets the stored samples back.
#pragma once

#include <array>
#include <string>
#include <string_view>

#include "engine/therapy/sample.hpp"

namespace bead::server {

// The column names, SI units in the names: t_s, x_m, ..., trial_index, state, safety_flags.
const std::array<std::string_view, 19>& telemetry_columns();

// "t_s,x_m,...,safety_flags\n".
std::string telemetry_csv_header();

// One CSV line (with its '\n'); a non-finite number is an empty cell.
void append_telemetry_csv_row(std::string& out, const engine::Sample& sample);

// One JSON array in the column order, e.g. [0.001,0.1,...,0,"running",0]; non-finite: null.
void append_telemetry_json_row(std::string& out, const engine::Sample& sample);

}  // namespace bead::server
