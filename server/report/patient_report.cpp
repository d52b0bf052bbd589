#include "server/report/patient_report.hpp"

#include <vector>

#include "server/report/html_text.hpp"
#include "server/report/local_time.hpp"
#include "server/report/report_page.hpp"
#include "server/report/svg_plot.hpp"

namespace bead::server {
namespace {

using nlohmann::json;

const json& member(const json& j, const std::string& name) {
  static const json null_value;
  return j.is_object() && j.contains(name) ? j.at(name) : null_value;
}

std::string text(const json& j, const std::string& name) {
  const json& v = member(j, name);
  return v.is_string() ? html_escape(v.get<std::string>()) : cell_text(v);
}

// A stored UTC time in the clinic's local time with its zone.
std::string local_text(const json& j, const std::string& name) {
  const json& v = member(j, name);
  return v.is_string() ? html_escape(local_time_text(v.get<std::string>())) : cell_text(v);
}

struct MetricChart {
  const char* name;
  const char* title;
  const char* unit;
};

// The charts drawn, in the order a therapist reads them: speed and timing, accuracy,
// smoothness, assistance.
const std::vector<MetricChart>& charts() {
  static const std::vector<MetricChart> kCharts = {
      {"movement_time_s", "Movement time", "time (s)"},
      {"peak_speed_m_per_s", "Peak speed", "speed (m/s)"},
      {"reaction_time_s", "Reaction time", "time (s)"},
      {"endpoint_error_m", "Endpoint error", "error (m)"},
      {"rms_deviation_m", "Deviation from the plan", "RMS (m)"},
      {"path_length_ratio", "Path length ratio", "1 = straight"},
      {"sparc", "Smoothness (SPARC)", "0 = smoothest"},
      {"ldlj", "Smoothness (LDLJ)", "0 = smoothest"},
      {"assistance_ratio", "Assistance ratio", "robot's share"},
      {"choice_correct", "Fork choices correct", "share"},
  };
  return kCharts;
}

}  // namespace

std::string patient_report_html(const json& patient, const json& sessions, const json& progress) {
  const std::string name = text(patient, "display_name");
  std::string body = "<h1>Progress report \u2014 " + name + "</h1>";
  body += "<dl class=\"facts\"><dt>Patient</dt><dd>" + name + " (id " +
          cell_text(member(patient, "id")) + ")</dd><dt>Birth year</dt><dd>" +
          cell_text(member(patient, "birth_year")) + "</dd><dt>Affected side</dt><dd>" +
          text(patient, "affected_side") + "</dd><dt>Registered</dt><dd>" +
          local_text(patient, "created_at") + "</dd>";
  if (!text(patient, "notes").empty())
    body += "<dt>Notes</dt><dd>" + text(patient, "notes") + "</dd>";
  body += "</dl>";

  const json& list = member(progress, "sessions");
  std::vector<std::vector<std::string>> rows;
  std::size_t n = 0;
  for (const json& s : list.is_array() ? list : json::array()) {
    ++n;
    std::string trials_total;
    for (const json& row : sessions.is_array() ? sessions : json::array())
      if (member(row, "id") == member(s, "session_id"))
        trials_total = cell_text(member(row, "trials_completed")) + " of " +
                       cell_text(member(row, "trials_total"));
    rows.push_back({std::to_string(n), cell_text(member(s, "session_id")),
                    local_text(s, "created_at"), text(s, "state"), trials_total,
                    cell_text(member(s, "trials"))});
  }
  body += "<section><h2>Sessions</h2>";
  if (rows.empty()) {
    body += "<p>No sessions yet.</p></section>";
    return report_page("Progress report \u2014 " + name, body);
  }
  body += html_table(
      {"#", "Session", "Created (UTC)", "State", "Trials completed", "Movements analysed"}, rows);
  body +=
      "</section><section><h2>Progress over sessions</h2><p>Each point is the median over "
      "a session's analysed movements (returns to the start left out); the x axis is the "
      "session number of the table above.</p><div class=\"plots\">";
  for (const MetricChart& chart : charts()) {
    PlotSeries series;
    series.markers = true;
    std::size_t i = 0;
    for (const json& s : list) {
      ++i;
      const json& v = member(member(s, "medians"), chart.name);
      if (!v.is_number()) continue;
      series.x.push_back(static_cast<double>(i));
      series.y.push_back(v.get<double>());
    }
    if (series.x.empty()) continue;
    PlotConfig config{chart.title, "session", std::string(chart.unit), 300, 220, false, true};
    body += svg_line_plot(config, {series});
  }
  body += "</div></section>";
  return report_page("Progress report \u2014 " + name, body);
}

}  // namespace bead::server
