#include "server/report/session_report.hpp"

#include <algorithm>
#include <cmath>

#include "engine/therapy/movement_schedule.hpp"
#include "server/json/median.hpp"
#include "server/json/plan_cache.hpp"
#include "server/json/plan_schema.hpp"
#include "server/json/record_json.hpp"
#include "server/report/html_text.hpp"
#include "server/report/local_time.hpp"
#include "server/report/report_page.hpp"
#include "server/report/session_comparison.hpp"
#include "server/report/svg_plot.hpp"

namespace bead::server {
namespace {

using engine::Result;
using nlohmann::json;

const json& member(const json& j, const char* name) {
  static const json null_value;
  return j.is_object() && j.contains(name) ? j.at(name) : null_value;
}

std::string text_of(const json& j, const char* name) {
  const json& v = member(j, name);
  return v.is_string() ? html_escape(v.get<std::string>()) : cell_text(v);
}

std::string facts(const std::vector<std::pair<std::string, std::string>>& items) {
  std::string out = "<dl class=\"facts\">";
  for (const auto& [k, v] : items) out += "<dt>" + k + "</dt><dd>" + v + "</dd>";
  return out + "</dl>";
}

// A stored time in the clinic's local time with its zone.
std::string time_of(const json& j, const char* name) {
  const json& v = member(j, name);
  return v.is_string() ? html_escape(local_time_text(v.get<std::string>())) : cell_text(v);
}

// Metres and metres per second are shown in centimetres (cm, cm/s), as on the dashboard.
json in_cm(const json& metres) {
  return metres.is_number() ? json(metres.get<double>() * 100.0) : metres;
}

std::string point_cell(const json& p) {
  if (!p.is_array() || p.size() != 3) return cell_text(p);
  return "(" + cell_text(in_cm(p[0]), 1) + ", " + cell_text(in_cm(p[1]), 1) + ", " +
         cell_text(in_cm(p[2]), 1) + ")";
}

// An exercise's kind or mode (`name`) by the plan schema's label ("Point to point",
// "Active-assisted"); anything else as it is.
std::string choice_label(const json& e, std::string_view name) {
  const json& v = member(e, std::string(name).c_str());
  if (!v.is_string()) return cell_text(v);
  const std::string text = v.get<std::string>();
  engine::ExerciseKind kind{};
  engine::TherapyMode mode{};
  if (name == "kind" && engine::exercise_kind_from_string(text, kind))
    return html_escape(kind_choice(kind).label);
  if (name == "mode" && engine::therapy_mode_from_string(text, mode))
    return html_escape(mode_choice(mode).label);
  return html_escape(text);
}
std::string kind_label(const json& e) {
  return choice_label(e, "kind");
}
std::string mode_label(const json& e) {
  return choice_label(e, "mode");
}

// Seconds as "42.5 s" or, from a minute, "12 min 05 s".
std::string duration_text(const json& seconds) {
  if (!seconds.is_number()) return cell_text(seconds);
  const double s = seconds.get<double>();
  if (s < 60.0) return cell_text(json(s), 1) + " s";
  const auto whole = static_cast<long long>(std::lround(s));
  const std::string rest = std::to_string(whole % 60);
  return std::to_string(whole / 60) + " min " + (rest.size() < 2 ? "0" : "") + rest + " s";
}

json number_or_null(double v) {
  return std::isfinite(v) ? json(v) : json();
}

// The first page: what a clinician reads in a minute.
std::string summary_section(const json& session, const json& patient, const json& trials) {
  int done = 0, reached = 0;
  std::vector<double> time_s, speed, error, sparc;
  for (const json& t : trials) {
    if (member(t, "is_return").is_boolean() && t.at("is_return").get<bool>()) continue;
    const json& outcome = member(t, "outcome");
    // As the session's row counts them: a reach the session's end cut short was not done.
    if (outcome == "aborted") continue;
    ++done;
    if (outcome == "reached" || outcome == "caught") ++reached;
    const json& m = member(t, "metrics");
    const auto add = [&m](std::vector<double>& to, const char* name) {
      const json& v = member(m, name);
      if (v.is_number()) to.push_back(v.get<double>());
    };
    add(time_s, "movement_time_s");
    add(speed, "peak_speed_m_per_s");
    add(error, "endpoint_error_m");
    add(sparc, "sparc");
  }
  double assistance = 0.0;
  int exercises = 0;
  std::string modes;
  for (const json& e : member(member(session, "plan"), "exercises")) {
    const json& a = member(e, "assistance");
    assistance += a.is_number() ? a.get<double>() : 1.0;
    ++exercises;
    const std::string mode = mode_label(e);
    if (modes.find(mode) == std::string::npos) modes += (modes.empty() ? "" : ", ") + mode;
  }
  const std::string state = text_of(session, "state");
  std::string out = "<section class=\"summary\"><h2>Summary</h2>";
  out +=
      facts({{"Patient", text_of(patient, "display_name") + " (affected side " +
                             text_of(patient, "affected_side") + ")"},
             {"Date", time_of(session, member(session, "started_at").is_string() ? "started_at"
                                                                                 : "created_at")},
             {"Therapist", member(session, "created_by_username").is_string()
                               ? text_of(session, "created_by_username")
                               : std::string("not recorded")},
             {"Session", "#" + cell_text(member(session, "id")) + ", " + state + " after " +
                             duration_text(member(session, "t_s")) + " of " +
                             duration_text(member(session, "duration_s")) + " planned"},
             {"Active time", member(session, "active_s").is_number()
                                 ? duration_text(member(session, "active_s")) + " (pauses left out)"
                                 : std::string("not recorded")},
             {"Reaches",
              std::to_string(done) + " done, " + std::to_string(reached) + " reached the target"},
             {"Assistance",
              (exercises ? cell_text(json(100.0 * assistance / exercises), 0) : std::string("—")) +
                  "% of the robot's help on average (" + modes + ")"},
             {"Typical reach", cell_text(number_or_null(median(time_s)), 2) + " s, peak " +
                                   cell_text(in_cm(number_or_null(median(speed))), 1) +
                                   " cm/s, missed the target by " +
                                   cell_text(in_cm(number_or_null(median(error))), 1) +
                                   " cm, smoothness (SPARC, closer to 0 is smoother) " +
                                   cell_text(number_or_null(median(sparc)), 2)}});
  return out + "</section>";
}

std::string plan_section(const json& session) {
  const json& plan = member(session, "plan");
  std::vector<std::vector<std::string>> rows;
  const json& exercises = member(plan, "exercises");
  for (std::size_t i = 0; exercises.is_array() && i < exercises.size(); ++i) {
    const json& e = exercises[i];
    std::string where;
    if (e.contains("targets")) {
      for (const auto& t : e.at("targets")) where += (where.empty() ? "" : " ") + point_cell(t);
    } else if (e.contains("to")) {
      where = point_cell(member(e, "from")) + " \u2192 " + point_cell(e.at("to"));
    } else if (e.contains("target")) {
      where = point_cell(e.at("target"));
    } else if (e.contains("launch")) {
      where = "ball from " + point_cell(member(e.at("launch"), "position"));
    }
    rows.push_back({std::to_string(i + 1), kind_label(e), mode_label(e), where,
                    cell_text(member(e, "repetitions"), 0), cell_text(member(e, "duration_s"), 2),
                    cell_text(member(e, "rest_s"), 2)});
  }
  std::string out = "<section><h2>Plan</h2>";
  out += html_table(
      {"#", "Exercise", "Mode", "Targets (cm)", "Repetitions", "Duration (s)", "Rest (s)"}, rows);
  return out + "</section>";
}

std::string trials_section(const json& trials) {
  std::vector<std::vector<std::string>> rows;
  for (const json& t : trials) {
    const json& m = member(t, "metrics");
    const std::string error = member(m, "error").is_string()
                                  ? "<span class=\"warn\">" + text_of(m, "error") + "</span>"
                                  : "";
    // Trials and exercises count from 1 here, as on the dashboard.
    const json& index = member(t, "index");
    const json& exercise = member(t, "exercise");
    rows.push_back(
        {index.is_number_integer() ? std::to_string(index.get<std::int64_t>() + 1)
                                   : cell_text(index),
         exercise.is_number_integer() ? std::to_string(exercise.get<std::int64_t>() + 1)
                                      : cell_text(exercise),
         kind_label(t), mode_label(t),
         text_of(t, "outcome") + (error.empty() ? "" : "<br>" + error),
         cell_text(member(m, "movement_time_s"), 2), cell_text(member(m, "reaction_time_s"), 2),
         cell_text(in_cm(member(m, "peak_speed_m_per_s")), 1),
         cell_text(in_cm(member(m, "endpoint_error_m")), 2),
         cell_text(in_cm(member(m, "rms_deviation_m")), 2),
         cell_text(member(m, "path_length_ratio"), 3), cell_text(member(m, "sparc"), 2),
         cell_text(member(m, "ldlj"), 2), cell_text(member(member(m, "min_jerk_fit"), "adequate")),
         cell_text(member(m, "assistance_ratio"), 2)});
  }
  std::string out = "<section><h2>Trials</h2>";
  if (rows.empty()) return out + "<p>No trials were recorded.</p></section>";
  out += html_table({"#", "Ex.", "Exercise", "Mode", "Outcome", "Movement time (s)",
                     "Reaction time (s)", "Peak speed (cm/s)", "Missed the target by (cm)",
                     "Off the path, RMS (cm)", "Path length ratio", "SPARC", "LDLJ",
                     "One smooth movement (min-jerk fit)", "Robot's share of the work"},
                    rows);
  return out + "</section>";
}

std::string plots_section(const SessionReportInput& in) {
  PlotSeries top_hand, side_hand, speed;
  top_hand.label = side_hand.label = "hand";
  speed.label = "hand speed";
  for (std::size_t i = 0; i < in.telemetry.hand.size(); ++i) {
    const Eigen::Vector3d p = in.telemetry.hand[i] * 100.0;  // cm
    top_hand.x.push_back(p.y());
    top_hand.y.push_back(p.x());
    side_hand.x.push_back(p.x());
    side_hand.y.push_back(p.z());
  }
  speed.x = in.telemetry.t_s;
  for (const double v : in.telemetry.speed_m_per_s) speed.y.push_back(v * 100.0);  // cm/s
  std::vector<PlotSeries> top, side;
  for (const auto& path : in.planned_paths) {
    PlotSeries t, s;
    t.color = s.color = "#c0392b";
    t.dashed = s.dashed = true;
    for (const Eigen::Vector3d& metres : path) {
      const Eigen::Vector3d p = metres * 100.0;  // cm
      t.x.push_back(p.y());
      t.y.push_back(p.x());
      s.x.push_back(p.x());
      s.y.push_back(p.z());
    }
    top.push_back(std::move(t));
    side.push_back(std::move(s));
  }
  if (!top.empty()) top.front().label = side.front().label = "planned";
  top.push_back(std::move(top_hand));
  side.push_back(std::move(side_hand));

  PlotConfig top_config{
      "Path, top view", "y, to the right (cm)", "x, forward (cm)", 460, 360, true};
  PlotConfig side_config{"Path, side view", "x, forward (cm)", "z, up (cm)", 460, 360, true};
  PlotConfig speed_config{"Hand speed", "session time (s)", "speed (cm/s)", 940, 260, false};
  std::string out = "<section><h2>Path and speed</h2><div class=\"plots\">";
  out += svg_line_plot(top_config, top);
  out += svg_line_plot(side_config, side);
  out += svg_line_plot(speed_config, {speed});
  out += "</div><p>" + std::to_string(in.telemetry.samples) + " samples recorded";
  if (in.telemetry.samples > static_cast<std::int64_t>(in.telemetry.t_s.size()))
    out += "; " + std::to_string(in.telemetry.t_s.size()) + " of them plotted";
  return out + ".</p></section>";
}

std::string events_section(const json& events) {
  std::vector<std::vector<std::string>> safety, states;
  for (const json& e : events) {
    const std::string kind = member(e, "kind").is_string() ? e.at("kind").get<std::string>() : "";
    if (kind == "state_changed") {
      states.push_back(
          {cell_text(member(e, "t_s"), 1), text_of(e, "state"), time_of(e, "created_at")});
    } else {
      safety.push_back({cell_text(member(e, "t_s"), 3), html_escape(kind),
                        cell_text(member(e, "value"), 3), time_of(e, "created_at")});
    }
  }
  std::string out = "<section><h2>Safety events</h2>";
  out += safety.empty() ? "<p>None: no limit acted during the session.</p>"
                        : html_table({"Time (s)", "Event", "Value", "At"}, safety);
  out += "<h2>State changes</h2>";
  out += html_table({"Time (s)", "State", "At"}, states);
  return out + "</section>";
}

}  // namespace

Result<TelemetryDigest> digest_telemetry(db::Store& store, std::int64_t session_id,
                                         std::size_t max_points) {
  TelemetryDigest d;
  auto count = store.count_samples(session_id);
  if (!count) return count.error();
  d.samples = *count;
  const std::int64_t stride = std::max<std::int64_t>(
      1, (d.samples + static_cast<std::int64_t>(max_points) - 1) /
             static_cast<std::int64_t>(std::max<std::size_t>(1, max_points)));
  std::int64_t k = 0;
  auto read = store.for_each_sample(session_id, [&](const engine::Sample& s) {
    if (k++ % stride != 0) return;
    d.t_s.push_back(s.t_s);
    d.hand.push_back(s.hand_position);
    d.speed_m_per_s.push_back(s.hand_velocity.norm());
  });
  if (!read) return read.error();
  return d;
}

std::string session_report_html(const SessionReportInput& in) {
  const json& s = in.session;
  const std::string title =
      "Session " + cell_text(member(s, "id")) + " \u2014 " + text_of(in.patient, "display_name");
  std::string body = "<h1>" + title + "</h1>";
  body += summary_section(s, in.patient, in.trials);
  body += comparison_section(in.comparison);
  body += "<h2>Session</h2>";
  body += facts({{"Patient", text_of(in.patient, "display_name") + " (id " +
                                 cell_text(member(in.patient, "id")) + ", affected side " +
                                 text_of(in.patient, "affected_side") + ")"},
                 {"Session", cell_text(member(s, "id")) + ", " + text_of(s, "pacing")},
                 {"State", text_of(s, "state")},
                 {"Created", time_of(s, "created_at")},
                 {"Started", time_of(s, "started_at")},
                 {"Ended", time_of(s, "ended_at")},
                 {"Session time", cell_text(member(s, "t_s"), 1) + " s of " +
                                      cell_text(member(s, "duration_s"), 1) + " s planned"},
                 {"Trials", cell_text(member(s, "trials_completed")) + " completed of " +
                                cell_text(member(s, "trials_total"))}});
  body += plan_section(s);
  body += trials_section(in.trials);
  body += plots_section(in);
  body += events_section(in.events);
  body += "<section class=\"signature\"><h2>Reviewed by</h2><p>Therapist: " + std::string(40, '_') +
          " &nbsp; Date: " + std::string(16, '_') + " &nbsp; Signature: " + std::string(30, '_') +
          "</p></section>";
  return report_page(title, body);
}

Result<std::string> render_session_report(const std::string& db_path, std::int64_t session_id,
                                          const engine::RobotConfig& robot) {
  PlanCache plans(robot, 1);
  return render_session_report(db_path, session_id, plans);
}

Result<std::string> render_session_report(const std::string& db_path, std::int64_t session_id,
                                          PlanCache& plans) {
  auto store = db::Store::open(db_path);
  if (!store) return store.error();
  auto session = store->get_session(session_id);
  if (!session) return session.error();
  auto patient = store->get_patient(session->patient_id);
  if (!patient) return patient.error();
  auto trials = store->list_trials(session_id);
  if (!trials) return trials.error();
  auto events = store->list_events(session_id);
  if (!events) return events.error();
  auto telemetry = digest_telemetry(*store, session_id);
  if (!telemetry) return telemetry.error();

  const auto plan = plans.get(session->plan_id, session->plan_json);
  const engine::MovementSchedule* schedule = schedule_of(plan);
  SessionReportInput in;
  auto history = store->list_sessions_for_patient(session->patient_id);
  if (!history) return history.error();
  in.comparison = compare_with_previous(*session, *trials, *history, [&](std::int64_t id) {
    auto rows = store->list_trials(id);
    return rows ? std::move(*rows) : std::vector<db::TrialRow>{};
  });
  in.session = stored_session_json(*session, schedule);
  in.patient = patient_json(*patient);
  in.trials = json::array();
  for (const auto& row : *trials) in.trials.push_back(trial_row_json(row));
  in.events = json::array();
  for (const auto& row : *events) in.events.push_back(event_row_json(row));
  in.telemetry = std::move(*telemetry);
  if (schedule) {
    for (const auto& m : schedule->movements) {
      for (std::size_t o = 0; o < m.option_count(); ++o) {
        const auto& path = m.option_path(o);
        std::vector<Eigen::Vector3d> points;
        const double T = path.duration_s();
        for (int i = 0; i <= 40; ++i) points.push_back(path.at(T * i / 40.0).position);
        in.planned_paths.push_back(std::move(points));
      }
    }
  }
  return session_report_html(in);
}

}  // namespace bead::server
