#include "db/trial_columns.hpp"

#include <gtest/gtest.h>

#include <set>
#include <sstream>
#include <string>

#include "db/store.hpp"
#include "tests/unit/db/test_support.hpp"

namespace bead::db {
namespace {

using testing::TempDir;

class TrialColumnsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto opened = Store::open(dir_.file("bead.db"));
    ASSERT_TRUE(opened.ok()) << opened.error().message;
    store_.emplace(std::move(opened.value()));
    NewPatient p;
    p.display_name = "P";
    auto patient = store_->create_patient(p);
    ASSERT_TRUE(patient.ok());
    NewSession s;
    s.patient_id = patient->id;
    s.plan_json = R"({"exercises":[]})";
    s.patient_model_json = R"({"strength":0,"seed":1})";
    s.pacing = "fast";
    auto session = store_->create_session(s);
    ASSERT_TRUE(session.ok());
    session_id_ = session->id;
  }

  Connection& sql() { return store_->database().connection(); }

  void insert(const TrialRow& row) {
    auto stmt = sql().prepare(trial_insert_sql());
    ASSERT_TRUE(stmt.ok()) << stmt.error().message;
    bind_trial(*stmt, row);
    auto ran = stmt->run();
    ASSERT_TRUE(ran.ok()) << ran.error().message;
  }

  TempDir dir_;
  std::optional<Store> store_;
  std::int64_t session_id_ = 0;
};

// Every field a different value, none a default, so that two swapped columns show.
TrialRow distinct_row(std::int64_t session_id) {
  TrialRow row;
  row.session_id = session_id;
  engine::TrialRecord& t = row.trial;
  t.index = 3;
  t.exercise_index = 4;
  t.repetition = 5;
  t.is_return = true;
  t.from = {0.11, 0.12, 0.13};
  t.target = {0.21, 0.22, 0.23};
  t.start_s = 1.5;
  t.end_s = 2.5;
  t.planned_duration_s = 0.9;
  t.movement_time_s = 0.8;
  t.rms_hand_bead_m = 0.011;
  t.max_hand_bead_m = 0.022;
  t.endpoint_error_m = 0.033;
  t.peak_speed_m_per_s = 0.44;
  t.completed = false;
  t.kind = engine::ExerciseKind::fork;
  t.mode = engine::TherapyMode::active;
  t.outcome = engine::TrialOutcome::timed_out;
  t.selected_target = 2;
  t.intended_target = 1;
  t.robot_initiated = true;
  t.initiation_s = 0.31;
  t.stalls = 7;
  t.assist_impulse_ns = 12.5;
  row.metrics_json = R"({"sparc":-1.5})";
  row.analysis_version = 9;
  return row;
}

TEST_F(TrialColumnsTest, EveryFieldReadsBackAsWritten) {
  const TrialRow written = distinct_row(session_id_);
  insert(written);
  auto rows = store_->list_trials(session_id_);
  ASSERT_TRUE(rows.ok()) << rows.error().message;
  ASSERT_EQ(rows->size(), 1u);
  const TrialRow& read = rows->front();
  const engine::TrialRecord& a = written.trial;
  const engine::TrialRecord& b = read.trial;
  EXPECT_EQ(read.session_id, written.session_id);
  EXPECT_EQ(b.index, a.index);
  EXPECT_EQ(b.exercise_index, a.exercise_index);
  EXPECT_EQ(b.repetition, a.repetition);
  EXPECT_EQ(b.is_return, a.is_return);
  EXPECT_EQ(b.from, a.from);
  EXPECT_EQ(b.target, a.target);
  EXPECT_EQ(b.start_s, a.start_s);
  EXPECT_EQ(b.end_s, a.end_s);
  EXPECT_EQ(b.planned_duration_s, a.planned_duration_s);
  EXPECT_EQ(b.movement_time_s, a.movement_time_s);
  EXPECT_EQ(b.rms_hand_bead_m, a.rms_hand_bead_m);
  EXPECT_EQ(b.max_hand_bead_m, a.max_hand_bead_m);
  EXPECT_EQ(b.endpoint_error_m, a.endpoint_error_m);
  EXPECT_EQ(b.peak_speed_m_per_s, a.peak_speed_m_per_s);
  EXPECT_EQ(b.completed, a.completed);
  EXPECT_EQ(b.kind, a.kind);
  EXPECT_EQ(b.mode, a.mode);
  EXPECT_EQ(b.outcome, a.outcome);
  EXPECT_EQ(b.selected_target, a.selected_target);
  EXPECT_EQ(b.intended_target, a.intended_target);
  EXPECT_EQ(b.robot_initiated, a.robot_initiated);
  EXPECT_EQ(b.initiation_s, a.initiation_s);
  EXPECT_EQ(b.stalls, a.stalls);
  EXPECT_EQ(b.assist_impulse_ns, a.assist_impulse_ns);
  EXPECT_EQ(read.metrics_json, written.metrics_json);
  EXPECT_EQ(read.analysis_version, written.analysis_version);
}

// The list names every column of the table, so a column added by a migration cannot be
// forgotten by the writer or the reader.
TEST_F(TrialColumnsTest, NamesEveryColumnOfTheTable) {
  std::set<std::string> table;
  auto info = sql().prepare("SELECT name FROM pragma_table_info('trials')");
  ASSERT_TRUE(info.ok());
  while (true) {
    auto row = info->step();
    ASSERT_TRUE(row.ok());
    if (!*row) break;
    table.insert(info->column_text(0));
  }
  std::set<std::string> listed;
  std::string names = trial_select_sql();
  names = names.substr(names.find(' ') + 1, names.find(" FROM") - names.find(' ') - 1);
  std::stringstream list(names);
  for (std::string name; std::getline(list, name, ',');)
    listed.insert(name.substr(name.find_first_not_of(' ')));
  EXPECT_EQ(listed, table);
}

TEST_F(TrialColumnsTest, AnUnknownOutcomeIsCorruptNamingTheColumn) {
  insert(distinct_row(session_id_));
  // A damaged file (the CHECK constraint would refuse it).
  ASSERT_TRUE(sql().exec("PRAGMA ignore_check_constraints = ON").ok());
  ASSERT_TRUE(sql().exec("UPDATE trials SET outcome = 'levitated'").ok());
  auto rows = store_->list_trials(session_id_);
  ASSERT_FALSE(rows.ok());
  EXPECT_EQ(rows.error().code, "db_corrupt");
  EXPECT_NE(rows.error().message.find("outcome 'levitated'"), std::string::npos)
      << rows.error().message;
}

}  // namespace
}  // namespace bead::db
