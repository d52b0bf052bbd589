// How often the services expand a stored plan into its movements (MovementSchedule::from_plan
// counts its runs): once when a plan is checked, once per plan row after a restart, never for a
// list of sessions, which shows each session's nominal duration as its row keeps it.
#include <gtest/gtest.h>

#include "engine/therapy/movement_schedule.hpp"
#include "server/json/plan_json.hpp"
#include "tests/unit/db/test_support.hpp"
#include "tests/unit/server/api/open_services.hpp"

namespace bead::server {
namespace {

using nlohmann::json;

const Principal kAdmin{"admin", "admin", 0, ""};

std::uint64_t expansions() {
  return engine::MovementSchedule::expansions();
}

TEST(PlanExpansions, ListingAThousandSessionsExpandsNoPlan) {
  db::testing::TempDir dir;
  const std::string db_path = dir.file("bead.db");
  std::int64_t patient_id = 0;
  std::int64_t session_id = 0;
  {
    auto service = testing::open_services(db_path);
    ASSERT_TRUE(service);
    auto patient = service->patients.create_patient({{"display_name", "EXP-1"}}, kAdmin);
    ASSERT_TRUE(patient.ok()) << patient.error().message;
    patient_id = patient->at("id").get<std::int64_t>();
    const json body = {{"patient_id", patient_id}, {"plan", demo_plan_json()}, {"pacing", "fast"}};
    for (int i = 0; i < 1000; ++i) {
      const auto before = expansions();
      auto created = service->sessions->create_session(body, kAdmin);
      ASSERT_TRUE(created.ok()) << created.error().message;
      ASSERT_EQ(expansions() - before, 1u) << "a new session's plan is checked, and expanded, once";
      EXPECT_EQ(created->at("movements").size(), 8u);
      session_id = created->at("id").get<std::int64_t>();
    }

    const auto before = expansions();
    auto list = service->sessions->list_patient_sessions(patient_id);
    ASSERT_TRUE(list.ok()) << list.error().message;
    EXPECT_EQ(list->at("sessions").size(), 1000u);
    for (const json& s : list->at("sessions")) {
      EXPECT_EQ(s.at("trials_total"), 8);
      EXPECT_DOUBLE_EQ(s.at("duration_s").get<double>(), 16.0) << s.at("id");
      EXPECT_FALSE(s.contains("movements"));
    }
    EXPECT_EQ(expansions(), before) << "listing 1,000 sessions expanded a plan";

    auto session = service->sessions->get_session(session_id);
    ASSERT_TRUE(session.ok()) << session.error().message;
    EXPECT_EQ(session->at("movements").size(), 8u);
    EXPECT_DOUBLE_EQ(session->at("duration_s").get<double>(), 16.0);
    EXPECT_EQ(expansions(), before) << "the session's plan was loaded when it was created";
  }

  // After a restart, each plan row is loaded once, when it is first needed.
  auto service = testing::open_services(db_path);
  ASSERT_TRUE(service);
  const auto before = expansions();
  auto list = service->sessions->list_patient_sessions(patient_id);
  ASSERT_TRUE(list.ok()) << list.error().message;
  ASSERT_EQ(list->at("sessions").size(), 1000u);
  for (const json& s : list->at("sessions"))
    EXPECT_DOUBLE_EQ(s.at("duration_s").get<double>(), 16.0) << s.at("id");
  EXPECT_EQ(expansions(), before);
  for (int i = 0; i < 3; ++i) {
    auto session = service->sessions->get_session(session_id);
    ASSERT_TRUE(session.ok()) << session.error().message;
    EXPECT_EQ(session->at("movements").size(), 8u);
  }
  EXPECT_EQ(expansions() - before, 1u) << "three reads of a session load its plan once";
}

TEST(PlanExpansions, SessionsOfASavedPlanShareItsLoadedPlan) {
  db::testing::TempDir dir;
  auto service = testing::open_services(dir.file("bead.db"));
  ASSERT_TRUE(service);
  auto patient = service->patients.create_patient({{"display_name", "EXP-2"}}, kAdmin);
  ASSERT_TRUE(patient.ok());
  const auto patient_id = patient->at("id").get<std::int64_t>();
  auto saved =
      service->patients.save_plan(patient_id, {{"name", "Reaching"}, {"plan", demo_plan_json()}});
  ASSERT_TRUE(saved.ok()) << saved.error().message;
  EXPECT_EQ(saved->at("trials_total"), 8);
  const auto before = expansions();
  for (int i = 0; i < 10; ++i) {
    auto created = service->sessions->create_session(
        {{"patient_id", patient_id}, {"plan_id", saved->at("id")}, {"pacing", "fast"}}, kAdmin);
    ASSERT_TRUE(created.ok()) << created.error().message;
    EXPECT_EQ(created->at("trials_total"), 8);
  }
  auto plans = service->patients.list_plans(patient_id);
  ASSERT_TRUE(plans.ok());
  EXPECT_DOUBLE_EQ(plans->at("plans")[0].at("duration_s").get<double>(), 16.0);
  auto list = service->sessions->list_patient_sessions(patient_id);
  ASSERT_TRUE(list.ok()) << list.error().message;
  ASSERT_EQ(list->at("sessions").size(), 10u);
  for (const json& s : list->at("sessions"))
    EXPECT_DOUBLE_EQ(s.at("duration_s").get<double>(), 16.0) << s.at("id");
  EXPECT_EQ(expansions(), before) << "the saved plan was loaded when it was saved";
}

}  // namespace
}  // namespace bead::server
