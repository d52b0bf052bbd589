#include "server/api/healthy_reference.hpp"

#include <gtest/gtest.h>

#include "server/json/patient_model_json.hpp"
#include "server/json/plan_json.hpp"

namespace bead::server {
namespace {

using nlohmann::json;

TEST(HealthyReference, ABandPerMetricFromSimulatedHealthyArmsSaidToBeSimulated) {
  const engine::RobotConfig robot;
  const json& reference = healthy_reference(robot);
  EXPECT_NE(reference["label"].get<std::string>().find("simulated"), std::string::npos);
  EXPECT_EQ(reference["mode"], "active");
  // What it ran is in the answer, and is a plan and patient models this build takes.
  EXPECT_TRUE(load_plan_json(reference["plan"], "plan", robot).ok());
  ASSERT_EQ(reference["patient_models"].size(), reference["patients"].get<std::size_t>());
  for (const json& model : reference["patient_models"])
    EXPECT_TRUE(patient_model_from_json(model, "patient_model").ok()) << model.dump();

  const json& metrics = reference["metrics"];
  for (const char* name : {"movement_time_s", "sparc", "ldlj", "path_length_ratio",
                           "peak_speed_m_per_s", "endpoint_error_m"}) {
    ASSERT_TRUE(metrics.contains(name)) << name << " in " << metrics.dump();
    EXPECT_LE(metrics[name]["low"].get<double>(), metrics[name]["high"].get<double>()) << name;
  }
  // Healthy reaches of 12 cm planned over 1.5 s: about that long, nearly straight, smooth.
  EXPECT_GT(metrics["movement_time_s"]["low"].get<double>(), 0.8);
  EXPECT_LT(metrics["movement_time_s"]["high"].get<double>(), 2.5);
  EXPECT_LT(metrics["path_length_ratio"]["high"].get<double>(), 1.2);
  EXPECT_GT(metrics["sparc"]["low"].get<double>(), -3.0);
  // Computed once: the same object again.
  EXPECT_EQ(&healthy_reference(robot), &reference);
}

}  // namespace
}  // namespace bead::server
