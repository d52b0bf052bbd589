#include "server/json/analysis_json.hpp"

#include <cmath>

#include "server/json/json_csv.hpp"
#include "server/json/json_reader.hpp"

namespace bead::server {
namespace {

nlohmann::json optional_number(const std::optional<double>& v) {
  return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
}

}  // namespace

nlohmann::json metrics_to_json(const engine::MovementMetrics& m) {
  return {{"onset_s", m.onset_s},
          {"offset_s", m.offset_s},
          {"movement_time_s", m.movement_time_s},
          {"reaction_time_s", optional_number(m.reaction_time_s)},
          {"peak_speed_m_per_s", m.peak_speed_m_per_s},
          {"peak_speed_time_s", m.peak_speed_time_s},
          {"mean_peak_speed_ratio", m.mean_peak_speed_ratio},
          {"speed_peaks", m.speed_peaks},
          {"pmv",
           {{"time_s", m.pmv.time_s},
            {"speed_m_per_s", m.pmv.speed_m_per_s},
            {"position", point_to_json(m.pmv.position)},
            {"distinct", m.pmv.distinct}}},
          {"path_length_m", m.path_length_m},
          {"path_length_ratio", m.path_length_ratio},
          {"max_deviation_m", optional_number(m.max_deviation_m)},
          {"rms_deviation_m", optional_number(m.rms_deviation_m)},
          {"endpoint_error_m", optional_number(m.endpoint_error_m)},
          {"min_jerk_fit",
           {{"residual_area_m2", m.min_jerk_fit.residual_area_m2},
            {"max_distance_m", m.min_jerk_fit.max_distance_m},
            {"adequate", m.min_jerk_fit.adequate},
            {"path_residual_area_m2", m.min_jerk_fit.path_residual_area_m2},
            {"path_adequate", m.min_jerk_fit.path_adequate}}},
          {"sparc", m.sparc},
          {"ldlj", m.ldlj},
          {"analysis_version", engine::kAnalysisVersion}};
}

nlohmann::json trial_metrics_to_json(const engine::TrialMetrics& t) {
  nlohmann::json j = t.movement ? metrics_to_json(*t.movement)
                                : nlohmann::json{{"error", t.movement.error().message},
                                                 {"analysis_version", engine::kAnalysisVersion}};
  j["robot_work_j"] = t.robot_work_j;
  j["patient_work_j"] = t.patient_work_j;
  j["assistance_ratio"] = t.assistance_ratio;
  j["choice_correct"] = t.choice_correct ? nlohmann::json(*t.choice_correct) : nlohmann::json();
  j["decision_time_s"] = optional_number(t.decision_time_s);
  j["interception"] = nullptr;
  if (t.interception) {
    j["interception"] = {{"time_s", t.interception->time_s},
                         {"position", point_to_json(t.interception->position)},
                         {"pmv_to_ip_s", optional_number(t.interception->pmv_to_ip_s)},
                         {"pmv_to_ip_m", optional_number(t.interception->pmv_to_ip_m)}};
  }
  return j;
}

std::string metrics_to_csv(const engine::MovementMetrics& m) {
  std::vector<CsvCell> cells;
  flatten_json("", metrics_to_json(m), cells);
  std::string header, row;
  for (const auto& [name, cell] : cells) {
    if (!header.empty()) {
      header += ',';
      row += ',';
    }
    header += name;
    row += csv_field(cell);
  }
  return header + "\n" + row + "\n";
}

}  // namespace bead::server
