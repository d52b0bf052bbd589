#include "server/json/progress_json.hpp"

#include <algorithm>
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
                                                  "robot_work_j",
                                                  "patient_work_j",
                                                  "choice_correct",
                                                  "decision_time_s"};
  return kNames;
}

nlohmann::json progress_json(std::int64_t patient_id, const std::vector<SessionTrials>& sessions) {
  nlohmann::json list = nlohmann::json::array();
  for (const SessionTrials& s : sessions) {
    nlohmann::json medians = nlohmann::json::object();
    for (const std::string& name : progress_metric_names()) {
      std::vector<double> values;
      bool boolean = false;
      for (const nlohmann::json& m : s.metrics) {
        const nlohmann::json* v = find(m, name);
        if (v == nullptr) continue;
        if (v->is_number()) values.push_back(v->get<double>());
        if (v->is_boolean()) {
          boolean = true;
          values.push_back(v->get<bool>() ? 1.0 : 0.0);
        }
      }
      if (values.empty()) continue;
      // A yes/no metric as the share of yes.
      medians[name] = boolean ? std::accumulate(values.begin(), values.end(), 0.0) /
                                    static_cast<double>(values.size())
                              : median(std::move(values));
    }
    list.push_back({{"session_id", s.session_id},
                    {"created_at", s.created_at},
                    {"state", s.state},
                    {"trials", s.metrics.size()},
                    {"medians", std::move(medians)}});
  }
  return {{"patient_id", patient_id}, {"metrics", progress_metric_names()}, {"sessions", list}};
}

}  // namespace bead::server
