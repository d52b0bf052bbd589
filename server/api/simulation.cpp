#include "server/api/simulation.hpp"

#include <algorithm>
#include <chrono>

#include "server/json/analysis_json.hpp"
#include "server/json/device_config_json.hpp"
#include "server/json/patient_model_json.hpp"
#include "server/json/plan_frame.hpp"
#include "server/json/plan_json.hpp"
#include "server/json/telemetry_frames.hpp"

namespace bead::server {

using nlohmann::json;

engine::Result<json> simulate_session(const json& plan_json, const json& patient_json,
                                      engine::SessionConfig config,
                                      const std::function<void(const engine::Sample&)>& on_sample) {
  // No patient and no calibration: places given as a share of reach are resolved against the
  // robot's whole reach (as a preview without a patient).
  auto framed = frame_plan_for_robot(plan_json, "plan", config.robot);
  if (!framed) return framed.error();
  auto plan = load_plan_json(framed->plan, "plan", config.robot);
  if (!plan) return plan.error();
  auto model = patient_model_from_json(patient_json, "patient_model");
  if (!model) return model.error();
  config.pacing = engine::Pacing::fast;
  engine::Session session(config, std::move(plan->schedule), *model);
  session.attach();
  if (auto started = session.request(engine::SessionCommand::start); !started)
    return started.error();

  json trials = json::array();
  json events = json::array();
  engine::TrialAnalyzer analyzer(session.schedule());
  engine::Sample sample;
  engine::TrialRecord trial;
  engine::SessionEvent event;
  std::uint64_t samples = 0;
  const auto wall_start = std::chrono::steady_clock::now();
  while (!session.finished()) {
    session.tick();
    while (session.samples().pop(sample)) {
      analyzer.add(sample);
      if (on_sample) on_sample(sample);
      ++samples;
    }
    while (session.trials().pop(trial)) {
      json t = trial_to_json(trial);
      t["metrics"] = trial_metrics_to_json(analyzer.analyze(trial));
      trials.push_back(std::move(t));
    }
    while (session.events().pop(event)) events.push_back(event_to_json(event));
  }
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return json{{"state", std::string(to_string(session.state()))},
              {"session_time_s", session.t_s()},
              {"ticks", session.ticks()},
              {"samples", samples},
              {"wall_time_s", wall_s},
              {"mean_tick_us",
               1e6 * wall_s / static_cast<double>(std::max<std::uint64_t>(1, session.ticks()))},
              {"device", device_config_to_json(config)},
              {"plan", plan_to_json(plan->plan)},
              {"patient_model", patient_model_to_json(*model)},
              {"trials", trials},
              {"events", events}};
}

}  // namespace bead::server
