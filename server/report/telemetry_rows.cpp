#include "server/report/telemetry_rows.hpp"

#include <cmath>

#include "server/json/json_csv.hpp"

namespace bead::server {
namespace {

template <class Cell>
void append_row(std::string& out, const engine::Sample& s, Cell number) {
  number(out, s.t_s);
  for (const Eigen::Vector3d* v : {&s.hand_position, &s.hand_velocity, &s.interaction_force,
                                   &s.bead_position, &s.command_force}) {
    for (int i = 0; i < 3; ++i) {
      out.push_back(',');
      number(out, (*v)[i]);
    }
  }
  out.push_back(',');
  out += std::to_string(s.trial_index);
}

}  // namespace

const std::array<std::string_view, 19>& telemetry_columns() {
  static const std::array<std::string_view, 19> columns = {
      "t_s",      "x_m",      "y_m",         "z_m",      "vx_m_per_s",  "vy_m_per_s", "vz_m_per_s",
      "fx_n",     "fy_n",     "fz_n",        "bead_x_m", "bead_y_m",    "bead_z_m",   "cmd_fx_n",
      "cmd_fy_n", "cmd_fz_n", "trial_index", "state",    "safety_flags"};
  return columns;
}

std::string telemetry_csv_header() {
  std::string out;
  for (const auto name : telemetry_columns()) {
    if (!out.empty()) out += ',';
    out += name;
  }
  return out + '\n';
}

void append_telemetry_csv_row(std::string& out, const engine::Sample& s) {
  append_row(out, s, [](std::string& o, double v) { append_number(o, v); });
  out.push_back(',');
  out += to_string(s.state);
  out.push_back(',');
  out += std::to_string(s.safety_flags);
  out.push_back('\n');
}

void append_telemetry_json_row(std::string& out, const engine::Sample& s) {
  out.push_back('[');
  append_row(out, s, [](std::string& o, double v) {
    if (std::isfinite(v)) {
      append_number(o, v);
    } else {
      o += "null";
    }
  });
  out += ",\"";
  out += to_string(s.state);
  out += "\",";
  out += std::to_string(s.safety_flags);
  out.push_back(']');
}

}  // namespace bead::server
