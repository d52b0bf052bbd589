#include "server/report/patient_report.hpp"

#include <chrono>
#include <cmath>
#include <cstdlib>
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
  double scale;  // from the stored unit to the one shown
};

// The charts drawn, in the order a therapist reads them: speed and timing, accuracy,
// smoothness, assistance.
const std::vector<MetricChart>& charts() {
  static const std::vector<MetricChart> kCharts = {
      {"movement_time_s", "Movement time", "time (s)", 1.0},
      {"peak_speed_m_per_s", "Peak speed", "speed (cm/s)", 100.0},
      {"reaction_time_s", "Reaction time", "time (s)", 1.0},
      {"endpoint_error_m", "Missed the target by", "distance (cm)", 100.0},
      {"rms_deviation_m", "Off the planned path", "RMS (cm)", 100.0},
      {"path_length_ratio", "Path length ratio", "1 = straight", 1.0},
      {"sparc", "Smoothness (SPARC)", "0 = smoothest", 1.0},
      {"ldlj", "Smoothness (LDLJ)", "0 = smoothest", 1.0},
      {"assistance_ratio", "Robot's share of the work", "%", 100.0},
      {"choice_correct", "Fork choices right", "%", 100.0},
  };
  return kCharts;
}

struct ModeSeries {
  const char* mode;
  const char* label;
  const char* color;
};
const ModeSeries kModes[] = {{"active", "active", "#0b6e79"},
                             {"active_assisted", "active-assisted", "#c05a00"},
                             {"passive", "passive (the robot's movement)", "#7b8794"}};

// Days from 1970-01-01 of an ISO date or time ("2026-03-14", "2026-03-14T10:00:00Z"); NaN when
// it is not one.
double day_number(const json& when) {
  if (!when.is_string() || when.get<std::string>().size() < 10) return std::nan("");
  const std::string t = when.get<std::string>();
  using namespace std::chrono;
  const year_month_day d{year(std::atoi(t.substr(0, 4).c_str())),
                         month(static_cast<unsigned>(std::atoi(t.substr(5, 2).c_str()))),
                         day(static_cast<unsigned>(std::atoi(t.substr(8, 2).c_str())))};
  if (!d.ok()) return std::nan("");
  return static_cast<double>(sys_days(d).time_since_epoch().count());
}

std::string duration_cell(const json& seconds) {
  if (!seconds.is_number()) return "\u2014";
  const auto s = static_cast<long long>(std::lround(seconds.get<double>()));
  const std::string rest = std::to_string(s % 60);
  return std::to_string(s / 60) + ":" + (rest.size() < 2 ? "0" : "") + rest;
}

std::string record_facts(const json& patient) {
  const std::string name = text(patient, "display_name");
  std::string out = "<dl class=\"facts\"><dt>Patient</dt><dd>" + name + " (id " +
                    cell_text(member(patient, "id")) + ")</dd><dt>Birth year</dt><dd>" +
                    cell_text(member(patient, "birth_year")) + "</dd>";
  if (!text(patient, "diagnosis").empty())
    out += "<dt>Diagnosis</dt><dd>" + text(patient, "diagnosis") + "</dd>";
  if (member(patient, "onset_date").is_string())
    out += "<dt>Onset</dt><dd>" + text(patient, "onset_date") + "</dd>";
  out += "<dt>Affected side</dt><dd>" + text(patient, "affected_side") +
         "</dd><dt>Dominant hand</dt><dd>" + text(patient, "dominant_hand") +
         "</dd><dt>Registered</dt><dd>" + local_text(patient, "created_at") + "</dd>";
  if (!text(patient, "notes").empty())
    out += "<dt>Notes</dt><dd>" + text(patient, "notes") + "</dd>";
  return out + "</dl>";
}

// The scale's label and how a score of it reads ("45 / 66 points", "1+").
std::pair<std::string, std::string> score_text(const json& score, const json& scales) {
  for (const json& scale : scales.is_array() ? scales : json::array()) {
    if (member(scale, "id") != member(score, "scale")) continue;
    std::string part;
    for (const json& p : member(scale, "parts").is_array() ? scale.at("parts") : json::array())
      if (member(p, "id") == member(score, "part")) part = ", " + text(p, "label");
    const std::string value = member(score, "grade").is_string()
                                  ? text(score, "grade")
                                  : cell_text(member(score, "score"), 0) + " / " +
                                        cell_text(member(scale, "maximum"), 0) + " " +
                                        text(scale, "unit");
    return {text(scale, "abbreviation") + part, value};
  }
  return {text(score, "scale"), cell_text(member(score, "score"))};
}

std::string scores_section(const json& scores) {
  const json& list = member(scores, "scores");
  std::string out = "<section><h2>Clinical scores</h2>";
  if (!list.is_array() || list.empty())
    return out + "<p>No clinical scores recorded.</p></section>";
  std::vector<std::vector<std::string>> rows;
  for (const json& s : list) {
    const auto [scale, value] = score_text(s, member(scores, "scales"));
    rows.push_back(
        {text(s, "assessed_on"), scale, value, text(s, "notes"), text(s, "recorded_by_username")});
  }
  return out + html_table({"Date", "Scale", "Score", "Notes", "Recorded by"}, rows) + "</section>";
}

}  // namespace

std::string patient_report_html(const json& patient, const json& sessions, const json& progress,
                                const json& scores) {
  const std::string name = text(patient, "display_name");
  std::string body = "<h1>Progress report \u2014 " + name + "</h1>";
  body += record_facts(patient);
  body += scores_section(scores);

  const json& list = member(progress, "sessions");
  std::vector<std::vector<std::string>> rows;
  std::size_t n = 0;
  for (const json& s : list.is_array() ? list : json::array()) {
    ++n;
    json row = json::object();
    for (const json& r : sessions.is_array() ? sessions : json::array())
      if (member(r, "id") == member(s, "session_id")) row = r;
    const json& done = member(row, "reaches_done");
    const std::string reaches =
        done.is_number_integer() && done.get<int>() > 0
            ? cell_text(member(row, "reaches_reached")) + " of " + cell_text(done)
            : "\u2014";
    const std::string state =
        text(s, "state") + (member(s, "ended_early") == true ? " (ended early)" : "");
    rows.push_back({std::to_string(n), cell_text(member(s, "session_id")),
                    local_text(s, member(s, "date").is_string() ? "date" : "created_at"), state,
                    text(row, "created_by_username"), duration_cell(member(row, "active_s")),
                    cell_text(member(row, "trials_completed")) + " of " +
                        cell_text(member(row, "trials_total")),
                    reaches, text(row, "notes")});
  }
  body += "<section><h2>Sessions</h2>";
  if (rows.empty()) {
    body += "<p>No sessions yet.</p></section>";
    return report_page("Progress report \u2014 " + name, body);
  }
  body += html_table({"#", "Session", "Date", "State", "Therapist", "Active (min:s)",
                      "Trials completed", "Reaches reached", "Notes"},
                     rows);
  const double first_day =
      day_number(member(list[0], "date").is_string() ? member(list[0], "date")
                                                     : member(list[0], "created_at"));
  body +=
      "</section><section><h2>Progress over sessions</h2><p>Each point is the median over a "
      "session's analysed movements (returns to the start left out), by the day since the "
      "first session; each therapy mode is a line of its own, and passive reaches show the "
      "robot's movement, not the patient's control.</p><div class=\"plots\">";
  for (const MetricChart& chart : charts()) {
    std::vector<PlotSeries> lines;
    for (const ModeSeries& mode : kModes) {
      PlotSeries series;
      series.markers = true;
      series.label = mode.label;
      series.color = mode.color;
      for (const json& s : list) {
        // Older progress answers have no modes: their medians pool every mode.
        const json& medians =
            member(s, "modes").is_object()
                ? member(member(member(s, "modes"), mode.mode), "medians")
                : (std::string(mode.mode) == "active" ? member(s, "medians") : json());
        const json& v = member(medians, chart.name);
        if (!v.is_number()) continue;
        const double day =
            day_number(member(s, "date").is_string() ? member(s, "date") : member(s, "created_at"));
        series.x.push_back(std::isfinite(day) && std::isfinite(first_day)
                               ? day - first_day
                               : static_cast<double>(series.x.size()));
        series.y.push_back(v.get<double>() * chart.scale);
      }
      if (!series.x.empty()) lines.push_back(std::move(series));
    }
    if (lines.empty()) continue;
    PlotConfig config{
        chart.title, "days since the first session", std::string(chart.unit), 300, 220, false,
        true};
    body += svg_line_plot(config, lines);
  }
  body += "</div></section>";
  return report_page("Progress report \u2014 " + name, body);
}

}  // namespace bead::server
