#include "server/json/progress_json.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>

#include "server/json/median.hpp"

namespace bead::server {
namespace {

// The metric at "a.b" in `metrics`, as a number (true/false as 1/0), or nothing.
const nlohmann::json* find(const nlohmann::json& metrics, const std::string& name) {
  const nlohmann::json* at = &metrics;
  std::size_t start = 0;
  while (true) {
    const std::size_t dot = name.find('.', start);
    const std::string key = name.substr(start, dot - start);
    if (!at->is_object() || !at->contains(key)) return nullptr;
    at = &(*at)[key];
    if (dot == std::string::npos) return at;
    start = dot + 1;
  }
}

}  // namespace

const std::vector<std::string>& progress_metric_names() {
  static const std::vector<std::string> kNames = {"movement_time_s",
                                                  "reaction_time_s",
                                                  "peak_speed_m_per_s",
                                                  "mean_peak_speed_ratio",
                                                  "speed_peaks",
                                                  "path_length_ratio",
                                                  "max_deviation_m",
                                                  "rms_deviation_m",
                                                  "endpoint_error_m",
                                                  "min_jerk_fit.residual_area_m2",
                                                  "sparc",
                                                  "ldlj",
                                                  "assistance_ratio",
                                                  "assistance",
                                                  "robot_work_j",
                                                  "patient_work_j",
                                                  "choice_correct",
                                                  "decision_time_s"};
  return kNames;
}

namespace {

// The values of the metric `name` over `trials` (true/false as 1/0); `boolean` says it is yes/no.
std::vector<double> values_of(const std::vector<const nlohmann::json*>& trials,
                              const std::string& name, bool& boolean) {
  std::vector<double> values;
  boolean = false;
  for (const nlohmann::json* m : trials) {
    const nlohmann::json* v = find(*m, name);
    if (v == nullptr) continue;
    if (v->is_number()) values.push_back(v->get<double>());
    if (v->is_boolean()) {
      boolean = true;
      values.push_back(v->get<bool>() ? 1.0 : 0.0);
    }
  }
  return values;
}

double quantile(std::vector<double> values, double q) {
  std::sort(values.begin(), values.end());
  const double rank = q * static_cast<double>(values.size() - 1);
  const auto below = static_cast<std::size_t>(std::floor(rank));
  const std::size_t above = std::min(below + 1, values.size() - 1);
  return values[below] + (rank - static_cast<double>(below)) * (values[above] - values[below]);
}

// The median of each metric over `trials` (a yes/no metric as the share of yes).
nlohmann::json medians_of(const std::vector<const nlohmann::json*>& trials) {
  nlohmann::json medians = nlohmann::json::object();
  for (const std::string& name : progress_metric_names()) {
    bool boolean = false;
    std::vector<double> values = values_of(trials, name, boolean);
    if (values.empty()) continue;
    medians[name] = boolean ? std::accumulate(values.begin(), values.end(), 0.0) /
                                  static_cast<double>(values.size())
                            : median(std::move(values));
  }
  return medians;
}

}  // namespace

SessionTrials analysed_session(const db::SessionRecord& session,
                               const std::vector<db::TrialRow>& trials) {
  SessionTrials t{session.id,
                  session.created_at,
                  std::string(to_string(session.state)),
                  {},
                  session.started_at};
  for (const auto& row : trials) {
    if (row.trial.is_return || row.analysis_version == 0) continue;
    nlohmann::json m = nlohmann::json::parse(row.metrics_json, nullptr, false);
    // The assistance the reach ran with, beside what the patient did with it.
    if (m.is_object() && !std::isnan(row.trial.assistance)) m["assistance"] = row.trial.assistance;
    if (m.is_object() && !m.contains("error"))
      t.trials.push_back({std::string(engine::to_string(row.trial.mode)), std::move(m)});
  }
  return t;
}

nlohmann::json progress_json(std::int64_t patient_id, const std::vector<SessionTrials>& sessions) {
  nlohmann::json list = nlohmann::json::array();
  for (const SessionTrials& s : sessions) {
    std::vector<const nlohmann::json*> all;
    std::map<std::string, std::vector<const nlohmann::json*>> by_mode;
    for (const AnalysedTrial& t : s.trials) {
      all.push_back(&t.metrics);
      by_mode[t.mode].push_back(&t.metrics);
    }
    nlohmann::json modes = nlohmann::json::object();
    for (const auto& [mode, trials] : by_mode)
      modes[mode] = {{"trials", trials.size()}, {"medians", medians_of(trials)}};
    list.push_back({{"session_id", s.session_id},
                    {"created_at", s.created_at},
                    {"date", s.started_at.value_or(s.created_at)},
                    {"state", s.state},
                    {"ended_early", s.state == "aborted" || s.state == "interrupted"},
                    {"trials", s.trials.size()},
                    {"medians", medians_of(all)},
                    {"modes", std::move(modes)}});
  }
  return {{"patient_id", patient_id}, {"metrics", progress_metric_names()}, {"sessions", list}};
}

nlohmann::json metric_bands(const std::vector<nlohmann::json>& trials, double low_quantile,
                            double high_quantile) {
  std::vector<const nlohmann::json*> all;
  for (const nlohmann::json& t : trials) all.push_back(&t);
  nlohmann::json bands = nlohmann::json::object();
  for (const std::string& name : progress_metric_names()) {
    bool boolean = false;
    std::vector<double> values = values_of(all, name, boolean);
    if (values.empty()) continue;
    bands[name] = {{"low", quantile(values, low_quantile)},
                   {"high", quantile(values, high_quantile)}};
  }
  return bands;
}

}  // namespace bead::server
