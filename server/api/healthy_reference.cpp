#include "server/api/healthy_reference.hpp"

#include <mutex>
#include <string>
#include <vector>

#include "server/api/simulation.hpp"
#include "server/json/progress_json.hpp"

namespace bead::server {
namespace {

using nlohmann::json;

// Reaches of 12 cm in the plane and one with a lift, out and back, as a first session would.
json reference_plan() {
  return {
      {"exercises",
       {{{"kind", "point_to_point"},
         {"mode", "active"},
         {"targets", {{0.12, 0.0, 0.0}, {0.0, 0.12, 0.0}, {0.0, -0.12, 0.0}, {0.08, 0.06, 0.05}}},
         {"return_to_start", true},
         {"duration_s", 1.5},
         {"rest_s", 0.5},
         {"repetitions", 2}}}}};
}

// Healthy arms differ a little in strength and quickness; a physiological tremor (well under a
// newton, near 9 Hz) whose phase and direction the seed sets.
std::vector<json> reference_patients() {
  std::vector<json> models;
  const double strengths[] = {1.0, 0.95, 0.9, 0.85, 1.0, 0.9};
  const double reactions[] = {0.25, 0.3, 0.2, 0.35, 0.3, 0.25};
  for (int i = 0; i < 6; ++i) {
    models.push_back({{"strength", strengths[i]},
                      {"seed", i + 1},
                      {"weight_support", 1.0},
                      {"reaction_time_s", reactions[i]},
                      {"tremor", {{"amplitude_n", 0.3}, {"frequency_hz", 8.5 + 0.2 * i}}}});
  }
  return models;
}

json compute(const engine::RobotConfig& robot) {
  const json plan = reference_plan();
  const std::vector<json> models = reference_patients();
  engine::SessionConfig config;
  config.robot = robot;
  std::vector<json> trials;
  for (const json& model : models) {
    auto result = simulate_session(plan, model, config);
    if (!result) continue;
    for (const json& t : (*result)["trials"])
      if (!t.value("is_return", false) && t.contains("metrics")) trials.push_back(t["metrics"]);
  }
  return {{"label", "Healthy simulated patients (middle 80 % of " + std::to_string(models.size()) +
                        " simulated healthy arms' own reaches; not measured people)"},
          {"mode", "active"},
          {"patients", models.size()},
          {"plan", plan},
          {"patient_models", models},
          {"metrics", metric_bands(trials, 0.1, 0.9)}};
}

}  // namespace

const json& healthy_reference(const engine::RobotConfig& robot) {
  // One robot per server process: the first call's is the one.
  static std::once_flag once;
  static json reference;
  std::call_once(once, [&] { reference = compute(robot); });
  return reference;
}

}  // namespace bead::server
