#include <gtest/gtest.h>

#include "db/store.hpp"
#include "tests/unit/db/test_support.hpp"

namespace bead::db {
namespace {

using testing::TempDir;

class ReachCalibrationsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto opened = Store::open(dir_.file("bead.db"));
    ASSERT_TRUE(opened.ok()) << opened.error().message;
    store_.emplace(std::move(opened.value()));
    ASSERT_TRUE(store_->database()
                    .connection()
                    .exec("INSERT INTO users (id, username, role, password_hash) VALUES "
                          "(4, 'ann', 'therapist', '$argon2id$x')")
                    .ok());
    NewPatient p;
    p.display_name = "P-1";
    patient_id_ = store_->create_patient(p)->id;
    NewPatient q;
    q.display_name = "P-2";
    other_patient_id_ = store_->create_patient(q)->id;
  }

  NewReachCalibration calibration(std::int64_t patient_id, double semi_axis) {
    NewReachCalibration c;
    c.patient_id = patient_id;
    c.workspace_json =
        R"({"centre":[0,0,0],"semi_axes_m":[)" + std::to_string(semi_axis) + R"(,0.1,0.05]})";
    c.points_json = "[[0.1,0,0],[0,0.1,0]]";
    c.point_count = 40;
    return c;
  }

  TempDir dir_;
  std::optional<Store> store_;
  std::int64_t patient_id_ = 0;
  std::int64_t other_patient_id_ = 0;
};

TEST_F(ReachCalibrationsTest, AnAddedCalibrationReadsBackWithWhoRecordedIt) {
  NewReachCalibration c = calibration(patient_id_, 0.15);
  c.notes = "seated, trunk strapped";
  c.recorded_by = 4;
  auto added = store_->add_reach_calibration(c);
  ASSERT_TRUE(added.ok()) << added.error().message;
  EXPECT_GT(added->id, 0);
  EXPECT_EQ(added->patient_id, patient_id_);
  EXPECT_EQ(added->session_id, std::nullopt);
  EXPECT_EQ(added->workspace_json, c.workspace_json);
  EXPECT_EQ(added->points_json, c.points_json);
  EXPECT_EQ(added->point_count, 40);
  EXPECT_EQ(added->notes, "seated, trunk strapped");
  EXPECT_EQ(added->recorded_by, std::optional<std::int64_t>(4));
  EXPECT_EQ(added->recorded_by_username, std::optional<std::string>("ann"));
  // UTC ISO-8601 with 'Z'.
  ASSERT_FALSE(added->created_at.empty());
  EXPECT_EQ(added->created_at.back(), 'Z') << added->created_at;

  // Given points, no one recording: no user.
  auto anonymous = store_->add_reach_calibration(calibration(patient_id_, 0.12));
  ASSERT_TRUE(anonymous.ok()) << anonymous.error().message;
  EXPECT_EQ(anonymous->recorded_by, std::nullopt);
  EXPECT_EQ(anonymous->recorded_by_username, std::nullopt);
  EXPECT_EQ(anonymous->notes, "");
}

TEST_F(ReachCalibrationsTest, TheSessionRecordedIsKept) {
  NewSession s;
  s.patient_id = patient_id_;
  s.plan_json = "{}";
  s.pacing = "fast";
  auto session = store_->create_session(s);
  ASSERT_TRUE(session.ok()) << session.error().message;
  NewReachCalibration c = calibration(patient_id_, 0.15);
  c.session_id = session->id;
  auto added = store_->add_reach_calibration(c);
  ASSERT_TRUE(added.ok()) << added.error().message;
  EXPECT_EQ(added->session_id, std::optional<std::int64_t>(session->id));
  auto latest = store_->latest_reach_calibration(patient_id_);
  ASSERT_TRUE(latest.ok());
  ASSERT_TRUE(latest->has_value());
  EXPECT_EQ((*latest)->session_id, std::optional<std::int64_t>(session->id));

  // A session that does not exist is refused and nothing is stored.
  NewReachCalibration unknown = calibration(patient_id_, 0.15);
  unknown.session_id = session->id + 100;
  EXPECT_FALSE(store_->add_reach_calibration(unknown).ok());
  EXPECT_EQ(store_->list_reach_calibrations(patient_id_)->size(), 1u);
}

// A calibration naming a session that does not exist is refused naming the session, not the
// patient.
TEST_F(ReachCalibrationsTest, AnUnknownSessionIsNamedAsTheSession) {
  NewReachCalibration c = calibration(patient_id_, 0.15);
  c.session_id = 555;
  auto added = store_->add_reach_calibration(c);
  ASSERT_FALSE(added.ok());
  EXPECT_EQ(added.error().code, "not_found");
  EXPECT_EQ(added.error().field, "session_id") << added.error().message;
  EXPECT_EQ(added.error().message.find("patient"), std::string::npos) << added.error().message;
}

TEST_F(ReachCalibrationsTest, HistoryIsKeptOldestFirstAndTheLatestIsTheNewest) {
  auto none = store_->latest_reach_calibration(patient_id_);
  ASSERT_TRUE(none.ok()) << none.error().message;
  EXPECT_FALSE(none->has_value());
  auto empty = store_->list_reach_calibrations(patient_id_);
  ASSERT_TRUE(empty.ok()) << empty.error().message;
  EXPECT_TRUE(empty->empty());

  const auto first = store_->add_reach_calibration(calibration(patient_id_, 0.11));
  const auto theirs = store_->add_reach_calibration(calibration(other_patient_id_, 0.19));
  const auto second = store_->add_reach_calibration(calibration(patient_id_, 0.13));
  const auto third = store_->add_reach_calibration(calibration(patient_id_, 0.12));
  ASSERT_TRUE(first.ok() && theirs.ok() && second.ok() && third.ok());

  auto list = store_->list_reach_calibrations(patient_id_);
  ASSERT_TRUE(list.ok()) << list.error().message;
  ASSERT_EQ(list->size(), 3u);
  EXPECT_EQ((*list)[0].id, first->id);
  EXPECT_EQ((*list)[1].id, second->id);
  EXPECT_EQ((*list)[2].id, third->id);
  for (const auto& c : *list) EXPECT_EQ(c.patient_id, patient_id_);

  auto latest = store_->latest_reach_calibration(patient_id_);
  ASSERT_TRUE(latest.ok()) << latest.error().message;
  ASSERT_TRUE(latest->has_value());
  EXPECT_EQ((*latest)->id, third->id);
  EXPECT_EQ((*latest)->workspace_json, third->workspace_json);

  auto other = store_->latest_reach_calibration(other_patient_id_);
  ASSERT_TRUE(other.ok());
  ASSERT_TRUE(other->has_value());
  EXPECT_EQ((*other)->id, theirs->id);
  EXPECT_EQ(store_->list_reach_calibrations(other_patient_id_)->size(), 1u);
}

TEST_F(ReachCalibrationsTest, AnUnknownPatientIsNotFoundAndStoresNothing) {
  auto added = store_->add_reach_calibration(calibration(99, 0.15));
  ASSERT_FALSE(added.ok());
  EXPECT_EQ(added.error().code, "not_found");
  EXPECT_EQ(added.error().field, "patient_id");
  EXPECT_NE(added.error().message.find("99"), std::string::npos) << added.error().message;

  auto list = store_->list_reach_calibrations(99);
  ASSERT_FALSE(list.ok());
  EXPECT_EQ(list.error().code, "not_found");
  EXPECT_EQ(list.error().field, "patient_id");
  EXPECT_TRUE(store_->list_reach_calibrations(patient_id_)->empty());
  EXPECT_TRUE(store_->list_reach_calibrations(other_patient_id_)->empty());
}

TEST_F(ReachCalibrationsTest, ACalibrationOfNoPointsIsRefused) {
  NewReachCalibration c = calibration(patient_id_, 0.15);
  c.point_count = 0;
  EXPECT_FALSE(store_->add_reach_calibration(c).ok());
  EXPECT_TRUE(store_->list_reach_calibrations(patient_id_)->empty());
}

TEST_F(ReachCalibrationsTest, CalibrationsSurviveReopening) {
  ASSERT_TRUE(store_->add_reach_calibration(calibration(patient_id_, 0.14)).ok());
  store_.reset();
  auto reopened = Store::open(dir_.file("bead.db"));
  ASSERT_TRUE(reopened.ok()) << reopened.error().message;
  auto latest = reopened->latest_reach_calibration(patient_id_);
  ASSERT_TRUE(latest.ok());
  ASSERT_TRUE(latest->has_value());
  EXPECT_EQ((*latest)->workspace_json, calibration(patient_id_, 0.14).workspace_json);
}

}  // namespace
}  // namespace bead::db
