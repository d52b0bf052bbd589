#include "server/json/patient_model_json.hpp"

#include "server/json/json_reader.hpp"
#include "server/json/value_excerpt.hpp"

namespace bead::server {
namespace {

constexpr std::size_t kMaxScriptedChoices = 1000;
constexpr long long kMaxTargetIndex = 49;  // a fork offers at most 50 targets

void read_tremor(JsonReader& parent, engine::TremorConfig& tremor) {
  if (!parent.ok() || !parent.has("tremor")) return;
  JsonReader r(parent.object().at("tremor"), parent.field("tremor"));
  r.only({"amplitude_n", "frequency_hz"});
  tremor.amplitude_n = r.number("amplitude_n", std::nullopt, 0.0, 10.0);
  tremor.frequency_hz = r.number("frequency_hz", std::nullopt, 0.5, 15.0);
  if (!r.ok()) parent.adopt(*r.error());
}

void read_intent(JsonReader& parent, engine::IntentConfig& intent) {
  if (!parent.ok() || !parent.has("intent")) return;
  const nlohmann::json& v = parent.object().at("intent");
  const std::string field = parent.field("intent");
  if (v.is_string() && v.get<std::string>() == "random") {
    intent.random = true;
    return;
  }
  if (!v.is_array() || v.empty() || v.size() > kMaxScriptedChoices) {
    parent.fail(field, engine::ErrorCode::invalid_field,
                "must be \"random\" or an array of 1 to " + std::to_string(kMaxScriptedChoices) +
                    " target indices (0 is the first offered target)");
    return;
  }
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (!v[i].is_number_integer() || v[i].get<long long>() < 0 ||
        v[i].get<long long>() > kMaxTargetIndex) {
      parent.fail(index_field(field, i), engine::ErrorCode::invalid_field,
                  "must be a target index from 0 to " + std::to_string(kMaxTargetIndex) + " (got " +
                      value_excerpt(v[i]) + ")");
      return;
    }
    intent.targets.push_back(static_cast<std::int32_t>(v[i].get<long long>()));
  }
}

}  // namespace

engine::Result<engine::PatientModel> patient_model_from_json(const nlohmann::json& j,
                                                             const std::string& path) {
  JsonReader r(j, path);
  r.only({"kind", "strength", "seed", "weight_support", "tone_ns_per_m", "tremor",
          "reaction_time_s", "fatigue_per_min", "intent", "input_cap_n", "reach_m"});
  engine::PatientModel m;
  const bool human = r.one_of("kind", "simulated", {"simulated", "human"}) == "human";
  if (human) m.kind = engine::PatientKind::human;
  // A person's push is theirs in full unless an impairment is simulated on top of it.
  m.strength = r.number("strength", human ? 1.0 : 0.0, 0.0, 1.0);
  if (r.has("input_cap_n") && !human)
    r.fail(r.field("input_cap_n"), engine::ErrorCode::unknown_field,
           "is taken only with \"kind\": \"human\" (a person at a patient screen)");
  m.input_cap_n = r.number("input_cap_n", 40.0, 1.0, 40.0);
  m.seed = static_cast<std::uint64_t>(r.integer("seed", 0, 0, (1LL << 53)));
  m.weight_support = r.number("weight_support", 1.0, 0.0, 1.0);
  m.tone_ns_per_m = r.number("tone_ns_per_m", 0.0, 0.0, 50.0);
  m.reaction_time_s = r.number("reaction_time_s", 0.3, 0.0, 3.0);
  m.fatigue_per_min = r.number("fatigue_per_min", 0.0, 0.0, 1.0);
  m.reach_m = r.number("reach_m", engine::kUnlimitedReachM, 0.01, engine::kUnlimitedReachM);
  read_tremor(r, m.tremor);
  read_intent(r, m.intent);
  if (!r.ok()) return *r.error();
  return m;
}

nlohmann::json patient_model_to_json(const engine::PatientModel& m) {
  nlohmann::json intent = "random";
  if (!m.intent.random) intent = m.intent.targets;
  nlohmann::json j = {
      {"strength", m.strength},
      {"seed", m.seed},
      {"weight_support", m.weight_support},
      {"tone_ns_per_m", m.tone_ns_per_m},
      {"tremor", {{"amplitude_n", m.tremor.amplitude_n}, {"frequency_hz", m.tremor.frequency_hz}}},
      {"reaction_time_s", m.reaction_time_s},
      {"fatigue_per_min", m.fatigue_per_min}};
  if (m.intent.random || !m.intent.targets.empty()) j["intent"] = intent;
  if (m.reach_m < engine::kUnlimitedReachM) j["reach_m"] = m.reach_m;
  if (m.kind == engine::PatientKind::human) {
    j["kind"] = "human";
    j["input_cap_n"] = m.input_cap_n;
  }
  return j;
}

}  // namespace bead::server
