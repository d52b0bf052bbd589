#include "server/report/session_comparison.hpp"

#include <cctype>
#include <cmath>
#include <functional>
#include <map>

#include "server/json/plan_schema.hpp"
#include "server/json/progress_json.hpp"
#include "server/report/html_text.hpp"
#include "server/report/local_time.hpp"
#include "server/report/report_page.hpp"

namespace bead::server {
namespace {

using nlohmann::json;

enum class Better { lower, higher, nearer_one };

struct KeyMetric {
  const char* key;
  const char* label;
  const char* unit;
  double scale;  // from the stored unit to the one shown
  int decimals;
  Better better;
  double same_within;  // in the unit shown: a smaller change is "about the same"
};

const KeyMetric kKeyMetrics[] = {
    {"movement_time_s", "Movement time", "s", 1.0, 2, Better::lower, 0.05},
    {"peak_speed_m_per_s", "Peak speed", "cm/s", 100.0, 1, Better::higher, 0.5},
    {"endpoint_error_m", "Missed the target by", "cm", 100.0, 1, Better::lower, 0.2},
    {"path_length_ratio", "Path length ratio (1 is straight)", "", 1.0, 3, Better::nearer_one,
     0.01},
    {"sparc", "Smoothness, SPARC (closer to 0 is smoother)", "", 1.0, 2, Better::higher, 0.05},
    {"assistance_ratio", "Robot's share of the work", "%", 100.0, 0, Better::lower, 2.0},
};

// The mode with the most analysed reaches in `s` (the first by name on a tie), or "".
std::string main_mode(const SessionTrials& s) {
  std::map<std::string, int> counts;
  for (const auto& t : s.trials) ++counts[t.mode];
  std::string best;
  int most = 0;
  for (const auto& [mode, n] : counts)
    if (n > most) best = mode, most = n;
  return best;
}

json medians_in_mode(const SessionTrials& s, const std::string& mode) {
  const json p = progress_json(0, {s});
  const json& modes = p["sessions"][0]["modes"];
  return modes.contains(mode) ? modes[mode]["medians"] : json();
}

double success(const db::SessionRecord& s) {
  return s.reaches_done > 0 ? static_cast<double>(s.reaches_reached) / s.reaches_done : -1.0;
}

std::string shown(double value, const char* unit, int decimals) {
  std::string text = cell_text(json(value), decimals);
  if (*unit == '%') return text + " %";
  return *unit ? text + " " + unit : text;
}

std::string change_words(double now, double before, Better better, double same_within,
                         const char* unit, int decimals) {
  const double change = now - before;
  if (std::abs(change) < same_within) return "about the same";
  bool improved = false;
  switch (better) {
    case Better::lower:
      improved = change < 0;
      break;
    case Better::higher:
      improved = change > 0;
      break;
    case Better::nearer_one:
      improved = std::abs(now - 1.0) < std::abs(before - 1.0);
      break;
  }
  const std::string sign = change > 0 ? "+" : "\u2212";
  return sign + shown(std::abs(change), unit, decimals) + (improved ? ", better" : ", worse");
}

}  // namespace

SessionComparison compare_with_previous(
    const db::SessionRecord& current, const std::vector<db::TrialRow>& current_trials,
    const std::vector<db::SessionRecord>& sessions,
    const std::function<std::vector<db::TrialRow>(std::int64_t)>& trials_of) {
  SessionComparison c;
  const SessionTrials now = analysed_session(current, current_trials);
  c.mode = main_mode(now);
  c.current_success = success(current);
  if (c.mode.empty()) return c;
  c.current = medians_in_mode(now, c.mode);
  // The list is newest first: the earlier sessions follow this one.
  bool after_current = false;
  for (const db::SessionRecord& s : sessions) {
    if (s.id == current.id) {
      after_current = true;
      continue;
    }
    if (!after_current) continue;
    json medians = medians_in_mode(analysed_session(s, trials_of(s.id)), c.mode);
    if (medians.is_null() || medians.empty()) continue;
    c.previous = std::move(medians);
    c.previous_session = s;
    c.previous_success = success(s);
    break;
  }
  return c;
}

std::string comparison_section(const SessionComparison& c) {
  std::string out = "<section class=\"comparison\"><h2>Against the previous session</h2>";
  if (c.mode.empty()) return out + "<p>This session has no analysed reaches.</p></section>";
  engine::TherapyMode therapy_mode{};
  const std::string mode = html_escape(engine::therapy_mode_from_string(c.mode, therapy_mode)
                                           ? std::string(mode_choice(therapy_mode).label)
                                           : c.mode);
  if (c.previous.is_null()) {
    std::string inline_mode = mode;
    if (!inline_mode.empty()) inline_mode[0] = static_cast<char>(std::tolower(inline_mode[0]));
    return out + "<p>No earlier session of this patient has " + inline_mode +
           " reaches to compare with.</p></section>";
  }
  const db::SessionRecord& p = c.previous_session;
  out += "<p>" + mode + " reaches, the median of each session's, beside session #" +
         std::to_string(p.id) + " of " +
         html_escape(local_time_text(p.started_at.value_or(p.created_at))) + ".</p>";
  std::vector<std::vector<std::string>> rows;
  if (c.current_success >= 0 && c.previous_success >= 0) {
    rows.push_back({"Reaches that reached the target", shown(100 * c.current_success, "%", 0),
                    shown(100 * c.previous_success, "%", 0),
                    change_words(100 * c.current_success, 100 * c.previous_success, Better::higher,
                                 2.0, "%", 0)});
  }
  for (const KeyMetric& m : kKeyMetrics) {
    const json& now = c.current.contains(m.key) ? c.current[m.key] : json();
    const json& before = c.previous.contains(m.key) ? c.previous[m.key] : json();
    if (!now.is_number() || !before.is_number()) continue;
    const double a = now.get<double>() * m.scale;
    const double b = before.get<double>() * m.scale;
    rows.push_back({m.label, shown(a, m.unit, m.decimals), shown(b, m.unit, m.decimals),
                    change_words(a, b, m.better, m.same_within, m.unit, m.decimals)});
  }
  out += html_table({"", "This session", "Session #" + std::to_string(p.id), "Change"}, rows);
  return out + "</section>";
}

}  // namespace bead::server
