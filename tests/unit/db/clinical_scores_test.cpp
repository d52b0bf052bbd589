#include <gtest/gtest.h>

#include "db/store.hpp"
#include "tests/unit/db/test_support.hpp"

namespace bead::db {
namespace {

using testing::TempDir;

class ClinicalScoresTest : public ::testing::Test {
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
  }

  NewClinicalScore score(std::string scale, std::string date, double value) {
    NewClinicalScore s;
    s.patient_id = patient_id_;
    s.scale = std::move(scale);
    s.assessed_on = std::move(date);
    s.score = value;
    s.recorded_by = 4;
    return s;
  }

  TempDir dir_;
  std::optional<Store> store_;
  std::int64_t patient_id_ = 0;
};

TEST_F(ClinicalScoresTest, ScoresAreListedByDateWithWhoRecordedThem) {
  ASSERT_TRUE(store_->add_clinical_score(score("fm_ue", "2026-11-20", 31)).ok());
  NewClinicalScore mas = score("mas", "2026-10-02", 1.5);
  mas.part = "elbow_flexors";
  mas.notes = "after botulinum toxin";
  auto added = store_->add_clinical_score(mas);
  ASSERT_TRUE(added.ok()) << added.error().message;
  EXPECT_EQ(added->recorded_by_username, std::optional<std::string>("ann"));
  EXPECT_FALSE(added->created_at.empty());
  ASSERT_TRUE(store_->add_clinical_score(score("fm_ue", "2026-10-02", 24)).ok());

  auto list = store_->list_clinical_scores(patient_id_);
  ASSERT_TRUE(list.ok()) << list.error().message;
  ASSERT_EQ(list->size(), 3u);
  // By date, then in the order entered.
  EXPECT_EQ((*list)[0].scale, "mas");
  EXPECT_EQ((*list)[0].part, std::optional<std::string>("elbow_flexors"));
  EXPECT_EQ((*list)[0].score, 1.5);
  EXPECT_EQ((*list)[0].notes, "after botulinum toxin");
  EXPECT_EQ((*list)[1].scale, "fm_ue");
  EXPECT_EQ((*list)[1].score, 24);
  EXPECT_EQ((*list)[2].assessed_on, "2026-11-20");
  EXPECT_EQ((*list)[2].part, std::nullopt);
}

TEST_F(ClinicalScoresTest, AnUnknownPatientIsNotFoundAndStoresNothing) {
  NewClinicalScore s = score("arat", "2026-10-02", 12);
  s.patient_id = 99;
  auto added = store_->add_clinical_score(s);
  ASSERT_FALSE(added.ok());
  EXPECT_EQ(added.error().code, "not_found");
  EXPECT_EQ(added.error().field, "patient_id");
  EXPECT_EQ(store_->list_clinical_scores(99).error().code, "not_found");
  EXPECT_TRUE(store_->list_clinical_scores(patient_id_)->empty());
}

TEST_F(ClinicalScoresTest, DeleteTakesOnlyThePatientsOwnScore) {
  const auto kept = store_->add_clinical_score(score("bbt", "2026-10-02", 18));
  NewPatient other;
  other.display_name = "P-2";
  const auto other_id = store_->create_patient(other)->id;
  auto status = store_->delete_clinical_score(other_id, kept->id);
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.error().code, "not_found");
  EXPECT_EQ(status.error().field, "score_id");
  EXPECT_EQ(store_->list_clinical_scores(patient_id_)->size(), 1u);
  ASSERT_TRUE(store_->delete_clinical_score(patient_id_, kept->id).ok());
  EXPECT_TRUE(store_->list_clinical_scores(patient_id_)->empty());
}

}  // namespace
}  // namespace bead::db
