#include "server/json/patient_model_json.hpp"

#include <gtest/gtest.h>

namespace bead::server {
namespace {

using nlohmann::json;

engine::Error model_error(const std::string& text) {
  auto r = patient_model_from_json(json::parse(text), "patient_model");
  EXPECT_FALSE(r.ok()) << text;
  return r.ok() ? engine::Error{} : r.error();
}

TEST(PatientModelJson, DefaultsAreALimpArmWithFullWeightSupport) {
  auto m = patient_model_from_json(json::parse(R"({"strength": 0, "seed": 7})"), "patient_model");
  ASSERT_TRUE(m.ok());
  EXPECT_EQ(m->seed, 7u);
  EXPECT_DOUBLE_EQ(m->weight_support, 1.0);
  EXPECT_DOUBLE_EQ(m->tone_ns_per_m, 0.0);
  EXPECT_DOUBLE_EQ(m->tremor.amplitude_n, 0.0);
  EXPECT_DOUBLE_EQ(m->reaction_time_s, 0.3);
  EXPECT_FALSE(m->intent.random);
  EXPECT_TRUE(m->intent.targets.empty());
}

TEST(PatientModelJson, ReadsEveryFieldAndWritesItBack) {
  const json in = json::parse(R"({"strength": 0.6, "seed": 3, "weight_support": 0.8,
      "tone_ns_per_m": 4, "tremor": {"amplitude_n": 1.5, "frequency_hz": 6},
      "reaction_time_s": 0.4, "fatigue_per_min": 0.05, "intent": [1, 0, 1]})");
  auto m = patient_model_from_json(in, "patient_model");
  ASSERT_TRUE(m.ok()) << m.error().message;
  EXPECT_DOUBLE_EQ(m->strength, 0.6);
  EXPECT_DOUBLE_EQ(m->tremor.frequency_hz, 6.0);
  EXPECT_EQ(m->intent.targets, (std::vector<std::int32_t>{1, 0, 1}));
  EXPECT_EQ(patient_model_to_json(*m), in);
  auto random = patient_model_from_json(json::parse(R"({"intent": "random"})"), "p");
  ASSERT_TRUE(random.ok());
  EXPECT_TRUE(random->intent.random);
  EXPECT_EQ(patient_model_to_json(*random)["intent"], "random");
}

TEST(PatientModelJson, RejectionsNameTheField) {
  EXPECT_EQ(model_error(R"({"strength": 2})").field, "patient_model.strength");
  EXPECT_EQ(model_error(R"({"seed": "x"})").field, "patient_model.seed");
  EXPECT_EQ(model_error(R"({"tone_ns_per_m": -1})").field, "patient_model.tone_ns_per_m");
  EXPECT_EQ(model_error(R"({"reaction_time_s": 9})").field, "patient_model.reaction_time_s");
  EXPECT_EQ(model_error(R"({"fatigue_per_min": 2})").field, "patient_model.fatigue_per_min");
  EXPECT_EQ(model_error(R"({"tremor": {"amplitude_n": 1}})").field,
            "patient_model.tremor.frequency_hz");
  EXPECT_EQ(model_error(R"({"tremor": {"amplitude_n": 1, "frequency_hz": 40}})").field,
            "patient_model.tremor.frequency_hz");
  EXPECT_EQ(model_error(R"({"tremor": {"amplitude_n": 1, "frequency_hz": 5, "x": 1}})").field,
            "patient_model.tremor.x");
  EXPECT_EQ(model_error(R"({"intent": "sometimes"})").field, "patient_model.intent");
  EXPECT_EQ(model_error(R"({"intent": []})").field, "patient_model.intent");
  const auto index = model_error(R"({"intent": [0, -1]})");
  EXPECT_EQ(index.field, "patient_model.intent[1]");
  EXPECT_NE(index.message.find("target index"), std::string::npos) << index.message;
  EXPECT_EQ(model_error(R"({"mass_kg": 3})").field, "patient_model.mass_kg");
}

TEST(PatientModelJson, AHumanPatientPushesInFullUnlessAnImpairmentIsSimulated) {
  auto person = patient_model_from_json(json::parse(R"({"kind": "human"})"), "patient_model");
  ASSERT_TRUE(person.ok()) << person.error().message;
  EXPECT_EQ(person->kind, engine::PatientKind::human);
  EXPECT_EQ(person->strength, 1.0);
  EXPECT_EQ(person->input_cap_n, 40.0);
  const json written = patient_model_to_json(*person);
  EXPECT_EQ(written["kind"], "human");
  auto again = patient_model_from_json(written, "patient_model");
  ASSERT_TRUE(again.ok()) << again.error().message;
  EXPECT_EQ(again->kind, engine::PatientKind::human);

  auto impaired =
      patient_model_from_json(json::parse(R"({"kind": "human", "strength": 0.4, "input_cap_n": 20,
                      "tremor": {"amplitude_n": 2, "frequency_hz": 5}})"),
                              "patient_model");
  ASSERT_TRUE(impaired.ok()) << impaired.error().message;
  EXPECT_EQ(impaired->strength, 0.4);
  EXPECT_EQ(impaired->input_cap_n, 20.0);

  // A simulated patient's JSON stays as it was.
  EXPECT_FALSE(patient_model_to_json(engine::PatientModel{}).contains("kind"));
  EXPECT_EQ(model_error(R"({"kind": "robot"})").field, "patient_model.kind");
  EXPECT_EQ(model_error(R"({"kind": "human", "input_cap_n": 41})").field,
            "patient_model.input_cap_n");
  EXPECT_EQ(model_error(R"({"input_cap_n": 20})").field, "patient_model.input_cap_n");
}

TEST(PatientModelJson, ReachIsReadCheckedAndWrittenOnlyWhenLimited) {
  auto unlimited = patient_model_from_json(json::parse(R"({"strength": 0.5})"), "patient_model");
  ASSERT_TRUE(unlimited.ok()) << unlimited.error().message;
  EXPECT_EQ(unlimited->reach_m, engine::kUnlimitedReachM);
  EXPECT_FALSE(patient_model_to_json(*unlimited).contains("reach_m"));

  const json in = json::parse(R"({"strength": 0.5, "reach_m": 0.08})");
  auto limited = patient_model_from_json(in, "patient_model");
  ASSERT_TRUE(limited.ok()) << limited.error().message;
  EXPECT_DOUBLE_EQ(limited->reach_m, 0.08);
  const json written = patient_model_to_json(*limited);
  EXPECT_EQ(written["reach_m"], 0.08);
  auto again = patient_model_from_json(written, "patient_model");
  ASSERT_TRUE(again.ok()) << again.error().message;
  EXPECT_DOUBLE_EQ(again->reach_m, 0.08);
  EXPECT_EQ(patient_model_to_json(*again), written);

  // The limits are accepted; 1 m is the robot's whole reach: as if not given.
  auto shortest = patient_model_from_json(json::parse(R"({"reach_m": 0.01})"), "patient_model");
  ASSERT_TRUE(shortest.ok()) << shortest.error().message;
  EXPECT_DOUBLE_EQ(shortest->reach_m, 0.01);
  EXPECT_EQ(patient_model_to_json(*shortest)["reach_m"], 0.01);
  auto whole = patient_model_from_json(json::parse(R"({"reach_m": 1})"), "patient_model");
  ASSERT_TRUE(whole.ok()) << whole.error().message;
  EXPECT_EQ(whole->reach_m, engine::kUnlimitedReachM);
  EXPECT_FALSE(patient_model_to_json(*whole).contains("reach_m"));

  EXPECT_EQ(model_error(R"({"reach_m": 0.005})").field, "patient_model.reach_m");
  EXPECT_EQ(model_error(R"({"reach_m": 0})").field, "patient_model.reach_m");
  EXPECT_EQ(model_error(R"({"reach_m": -0.1})").field, "patient_model.reach_m");
  EXPECT_EQ(model_error(R"({"reach_m": 1.01})").field, "patient_model.reach_m");
  EXPECT_EQ(model_error(R"({"reach_m": "short"})").field, "patient_model.reach_m");
}

TEST(PatientModelJson, AHugeIntentEntryGivesAShortMessage) {
  const auto e = model_error(R"({"intent": [0, ")" + std::string(500'000, '7') + R"("]})");
  EXPECT_EQ(e.field, "patient_model.intent[1]");
  EXPECT_LT(e.message.size(), 160u) << e.message;
}

}  // namespace
}  // namespace bead::server
