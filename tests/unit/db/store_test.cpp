#include "db/store.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <limits>

#include "db/statement.hpp"
#include "db/telemetry_codec.hpp"
#include "tests/unit/db/test_support.hpp"

namespace bead::db {
namespace {

using engine::SessionState;
using testing::make_sample;
using testing::same_sample;
using testing::TempDir;

class StoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto opened = Store::open(dir_.file("bead.db"));
    ASSERT_TRUE(opened.ok()) << opened.error().message;
    store_.emplace(std::move(opened.value()));
  }

  Store& store() { return *store_; }
  Connection& sql() { return store_->database().connection(); }

  std::int64_t count(const std::string& table) {
    auto n = sql().query_int64("SELECT count(*) FROM " + table);
    EXPECT_TRUE(n.ok());
    return n.ok() ? *n : -1;
  }

  PatientRecord patient(const std::string& name = "P-014") {
    NewPatient p;
    p.display_name = name;
    p.birth_year = 1958;
    p.affected_side = "left";
    p.notes = "MCA stroke";
    auto created = store().create_patient(p);
    EXPECT_TRUE(created.ok()) << created.error().message;
    return created.value();
  }

  SessionRecord session(std::int64_t patient_id) {
    NewSession s;
    s.patient_id = patient_id;
    s.plan_json = R"({"exercises":[]})";
    s.patient_model_json = R"({"strength":0,"seed":7})";
    s.pacing = "fast";
    s.trials_total = 8;
    auto created = store().create_session(s);
    EXPECT_TRUE(created.ok()) << created.error().message;
    return created.value();
  }

  // Inserts telemetry blocks directly (the writer has its own tests).
  void insert_blocks(std::int64_t session_id, int blocks, int per_block) {
    auto stmt = sql().prepare(
        "INSERT INTO telemetry (session_id, seq, t0_s, sample_count, data) "
        "VALUES (?1, ?2, ?3, ?4, ?5)");
    ASSERT_TRUE(stmt.ok());
    for (int b = 0; b < blocks; ++b) {
      std::vector<engine::Sample> samples;
      for (int k = 0; k < per_block; ++k) samples.push_back(make_sample(b * per_block + k));
      const auto blob = pack_samples(samples);
      stmt->reset();
      stmt->bind_int64(1, session_id);
      stmt->bind_int64(2, b);
      stmt->bind_double(3, samples.front().t_s);
      stmt->bind_int64(4, per_block);
      stmt->bind_blob(5, blob);
      ASSERT_TRUE(stmt->run().ok());
    }
  }

  TempDir dir_;
  std::optional<Store> store_;
};

// "YYYY-MM-DDTHH:MM:SSZ"
bool is_iso8601_utc(const std::string& s) {
  const std::string shape = "dddd-dd-ddTdd:dd:ddZ";
  if (s.size() != shape.size()) return false;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const bool ok =
        shape[i] == 'd' ? std::isdigit(static_cast<unsigned char>(s[i])) != 0 : s[i] == shape[i];
    if (!ok) return false;
  }
  return true;
}

TEST_F(StoreTest, CreateAndGetPatient) {
  const auto created = patient();
  EXPECT_GT(created.id, 0);
  EXPECT_TRUE(is_iso8601_utc(created.created_at)) << created.created_at;

  auto got = store().get_patient(created.id);
  ASSERT_TRUE(got.ok());
  EXPECT_EQ(got->id, created.id);
  EXPECT_EQ(got->display_name, "P-014");
  EXPECT_EQ(got->birth_year, 1958);
  EXPECT_EQ(got->affected_side, "left");
  EXPECT_EQ(got->notes, "MCA stroke");
  EXPECT_EQ(got->created_at, created.created_at);
}

TEST_F(StoreTest, PatientWithoutOptionalFields) {
  NewPatient p;
  p.display_name = "P-\xC3\xA9";  // UTF-8 survives
  auto created = store().create_patient(p);
  ASSERT_TRUE(created.ok());
  auto got = store().get_patient(created->id);
  ASSERT_TRUE(got.ok());
  EXPECT_FALSE(got->birth_year.has_value());
  EXPECT_EQ(got->affected_side, "unknown");
  EXPECT_EQ(got->notes, "");
  EXPECT_EQ(got->display_name, "P-\xC3\xA9");
}

TEST_F(StoreTest, BadAffectedSideIsAFieldError) {
  NewPatient p;
  p.display_name = "x";
  p.affected_side = "up";
  auto created = store().create_patient(p);
  ASSERT_FALSE(created.ok());
  EXPECT_EQ(created.error().code, "invalid_field");
  EXPECT_EQ(created.error().field, "affected_side");
  EXPECT_EQ(count("patients"), 0);
}

TEST_F(StoreTest, UnknownPatientIsNotFound) {
  auto got = store().get_patient(999);
  ASSERT_FALSE(got.ok());
  EXPECT_EQ(got.error().code, "not_found");
  EXPECT_NE(got.error().message.find("999"), std::string::npos);
}

TEST_F(StoreTest, ListPatientsNewestFirst) {
  auto empty = store().list_patients();
  ASSERT_TRUE(empty.ok());
  EXPECT_TRUE(empty->empty());
  const auto a = patient("A");
  const auto b = patient("B");
  const auto c = patient("C");
  auto list = store().list_patients();
  ASSERT_TRUE(list.ok());
  ASSERT_EQ(list->size(), 3u);
  EXPECT_EQ((*list)[0].id, c.id);
  EXPECT_EQ((*list)[1].id, b.id);
  EXPECT_EQ((*list)[2].id, a.id);
}

TEST_F(StoreTest, CreateSessionStoresPlanAndSession) {
  const auto p = patient();
  const auto s = session(p.id);
  EXPECT_GT(s.id, 0);
  EXPECT_EQ(s.patient_id, p.id);
  EXPECT_GT(s.plan_id, 0);
  EXPECT_EQ(s.plan_json, R"({"exercises":[]})");
  EXPECT_EQ(s.patient_model_json, R"({"strength":0,"seed":7})");
  EXPECT_EQ(s.pacing, "fast");
  EXPECT_EQ(s.state, SessionState::created);
  EXPECT_TRUE(is_iso8601_utc(s.created_at));
  EXPECT_FALSE(s.started_at.has_value());
  EXPECT_FALSE(s.ended_at.has_value());
  EXPECT_FALSE(s.end_t_s.has_value());
  EXPECT_EQ(s.trials_total, 8);
  EXPECT_EQ(s.trials_completed, 0);
  EXPECT_EQ(s.deadline_misses, 0);
  EXPECT_EQ(count("plans"), 1);
  EXPECT_EQ(*sql().query_int64("SELECT patient_id FROM plans"), p.id);

  auto got = store().get_session(s.id);
  ASSERT_TRUE(got.ok());
  EXPECT_EQ(got->plan_json, s.plan_json);
  EXPECT_EQ(got->created_at, s.created_at);
}

TEST_F(StoreTest, ASessionKeepsItsPlansNominalDuration) {
  const auto p = patient();
  EXPECT_EQ(session(p.id).duration_s, std::nullopt);  // none given
  NewSession n;
  n.patient_id = p.id;
  n.plan_json = R"({"exercises":[]})";
  n.pacing = "fast";
  n.duration_s = 16.0;
  auto created = store().create_session(n);
  ASSERT_TRUE(created.ok()) << created.error().message;
  EXPECT_EQ(created->duration_s, std::optional<double>(16.0));
  auto listed = store().list_sessions_for_patient(p.id);
  ASSERT_TRUE(listed.ok());
  EXPECT_EQ(listed->front().duration_s, std::optional<double>(16.0));

  n.duration_s = -1.0;
  auto negative = store().create_session(n);
  ASSERT_FALSE(negative.ok());
  EXPECT_EQ(negative.error().field, "duration_s");
  n.duration_s = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(store().create_session(n).error().field, "duration_s");
  EXPECT_EQ(count("sessions"), 2);
}

// Sessions from before schema version 5 (no duration_s) are filled in plan by plan.
TEST_F(StoreTest, SessionsWithoutDurationAreFilledInByPlan) {
  const auto p = patient();
  const auto a = session(p.id);
  const auto b = session(p.id);
  NewSession same_plan;
  same_plan.patient_id = p.id;
  same_plan.plan_id = b.plan_id;
  same_plan.pacing = "fast";
  const auto b2 = store().create_session(same_plan).value();
  same_plan.duration_s = 4.0;  // a newer session of the same plan, with its duration
  const auto b3 = store().create_session(same_plan).value();

  auto missing = store().plans_missing_session_durations(0, 100);
  ASSERT_TRUE(missing.ok()) << missing.error().message;
  ASSERT_EQ(missing->size(), 2u);
  EXPECT_EQ((*missing)[0].id, a.plan_id);
  EXPECT_EQ((*missing)[1].id, b.plan_id);
  EXPECT_EQ((*missing)[0].spec_json, R"({"exercises":[]})");
  // Paged by id.
  auto first = store().plans_missing_session_durations(0, 1);
  ASSERT_TRUE(first.ok());
  ASSERT_EQ(first->size(), 1u);
  auto after = store().plans_missing_session_durations(first->front().id, 1);
  ASSERT_TRUE(after.ok());
  ASSERT_EQ(after->size(), 1u);
  EXPECT_EQ(after->front().id, b.plan_id);

  auto filled = store().fill_session_durations({{b.plan_id, 2.5}});
  ASSERT_TRUE(filled.ok()) << filled.error().message;
  EXPECT_EQ(*filled, 2);  // b and b2; b3 keeps its own
  EXPECT_EQ(store().get_session(b.id)->duration_s, std::optional<double>(2.5));
  EXPECT_EQ(store().get_session(b2.id)->duration_s, std::optional<double>(2.5));
  EXPECT_EQ(store().get_session(b3.id)->duration_s, std::optional<double>(4.0));
  EXPECT_EQ(store().get_session(a.id)->duration_s, std::nullopt);
  missing = store().plans_missing_session_durations(0, 100);
  ASSERT_TRUE(missing.ok());
  ASSERT_EQ(missing->size(), 1u);
  EXPECT_EQ(missing->front().id, a.plan_id);
  EXPECT_EQ(*store().fill_session_durations({{a.plan_id, 1.0}}), 1);
  EXPECT_TRUE(store().plans_missing_session_durations(0, 100)->empty());
  EXPECT_EQ(*store().fill_session_durations({}), 0);
}

TEST_F(StoreTest, SessionForUnknownPatientInsertsNothing) {
  NewSession s;
  s.patient_id = 4242;
  s.plan_json = "{}";
  auto created = store().create_session(s);
  ASSERT_FALSE(created.ok());
  EXPECT_EQ(created.error().code, "not_found");
  EXPECT_EQ(created.error().field, "patient_id");
  EXPECT_NE(created.error().message.find("4242"), std::string::npos);
  EXPECT_EQ(count("plans"), 0);
  EXPECT_EQ(count("sessions"), 0);
  // The connection is still usable (no transaction left open).
  EXPECT_TRUE(sqlite3_get_autocommit(sql().handle()));
  EXPECT_TRUE(store()
                  .create_patient(NewPatient{"ok", std::nullopt, "unknown", "", std::nullopt, "",
                                             std::nullopt, "unknown"})
                  .ok());
}

TEST_F(StoreTest, BadPacingIsAFieldError) {
  const auto p = patient();
  NewSession s;
  s.patient_id = p.id;
  s.pacing = "slow";
  auto created = store().create_session(s);
  ASSERT_FALSE(created.ok());
  EXPECT_EQ(created.error().field, "pacing");
  EXPECT_EQ(count("plans"), 0);
}

TEST_F(StoreTest, UnknownSessionIsNotFound) {
  EXPECT_EQ(store().get_session(77).error().code, "not_found");
  EXPECT_EQ(store().list_trials(77).error().code, "not_found");
  EXPECT_EQ(store().list_events(77).error().code, "not_found");
  EXPECT_EQ(store().for_each_sample(77, [](const engine::Sample&) {}).error().code, "not_found");
  EXPECT_EQ(store().set_session_state(77, SessionState::running).error().code, "not_found");
  EXPECT_EQ(store().list_sessions_for_patient(77).error().code, "not_found");
}

TEST_F(StoreTest, ListSessionsForPatientNewestFirst) {
  const auto p = patient("A");
  const auto q = patient("B");
  const auto s1 = session(p.id);
  const auto other = session(q.id);
  const auto s2 = session(p.id);
  auto list = store().list_sessions_for_patient(p.id);
  ASSERT_TRUE(list.ok());
  ASSERT_EQ(list->size(), 2u);
  EXPECT_EQ((*list)[0].id, s2.id);
  EXPECT_EQ((*list)[1].id, s1.id);
  auto none = store().list_sessions_for_patient(patient("C").id);
  ASSERT_TRUE(none.ok());
  EXPECT_TRUE(none->empty());
  (void)other;
}

TEST_F(StoreTest, SetSessionState) {
  const auto s = session(patient().id);
  SessionStateUpdate started;
  started.started_at = "2026-12-14T19:30:00Z";
  ASSERT_TRUE(store().set_session_state(s.id, SessionState::running, started).ok());
  auto got = store().get_session(s.id);
  ASSERT_TRUE(got.ok());
  EXPECT_EQ(got->state, SessionState::running);
  EXPECT_EQ(got->started_at, "2026-12-14T19:30:00Z");

  SessionStateUpdate ended;
  ended.ended_at = "2026-12-14T19:31:00Z";
  ended.end_t_s = 60.5;
  ended.deadline_misses = 3;
  ASSERT_TRUE(store().set_session_state(s.id, SessionState::stopped, ended).ok());
  got = store().get_session(s.id);
  EXPECT_EQ(got->state, SessionState::stopped);
  EXPECT_EQ(got->started_at, "2026-12-14T19:30:00Z");  // kept
  EXPECT_EQ(got->ended_at, "2026-12-14T19:31:00Z");
  EXPECT_EQ(got->end_t_s, 60.5);
  EXPECT_EQ(got->deadline_misses, 3);
  EXPECT_EQ(count("events"), 0);  // no event from this path
}

TEST_F(StoreTest, TrialsEventsAndMetrics) {
  const auto s = session(patient().id);
  ASSERT_TRUE(sql()
                  .exec("INSERT INTO trials (session_id, idx, exercise_index, repetition, "
                        "is_return, from_x, from_y, from_z, target_x, target_y, target_z, start_s, "
                        "end_s, planned_duration_s, movement_time_s, rms_hand_bead_m, "
                        "max_hand_bead_m, endpoint_error_m, peak_speed_m_per_s, completed) VALUES "
                        "(" +
                        std::to_string(s.id) +
                        ", 1, 0, 0, 1, 0.1, 0, 0, 0, 0, 0, 2.0, 3.5, 1.5, 1.4, 0.001, 0.002, "
                        "0.0004, 0.15, 0), (" +
                        std::to_string(s.id) +
                        ", 0, 0, 0, 0, 0, 0, 0, 0.12, 0, 0, 0.5, 2.0, 1.5, 1.43, 0.0011, 0.002, "
                        "0.0004, 0.15, 1)")
                  .ok());
  auto trials = store().list_trials(s.id);
  ASSERT_TRUE(trials.ok()) << trials.error().message;
  ASSERT_EQ(trials->size(), 2u);
  const auto& t0 = (*trials)[0];
  EXPECT_EQ(t0.session_id, s.id);
  EXPECT_EQ(t0.trial.index, 0);
  EXPECT_FALSE(t0.trial.is_return);
  EXPECT_EQ(t0.trial.target, Eigen::Vector3d(0.12, 0, 0));
  EXPECT_EQ(t0.trial.start_s, 0.5);
  EXPECT_EQ(t0.trial.movement_time_s, 1.43);
  EXPECT_TRUE(t0.trial.completed);
  EXPECT_EQ(t0.metrics_json, "{}");
  EXPECT_EQ(t0.analysis_version, 0);
  EXPECT_TRUE((*trials)[1].trial.is_return);
  EXPECT_FALSE((*trials)[1].trial.completed);
  EXPECT_EQ(store().get_session(s.id)->trials_completed, 1);

  ASSERT_TRUE(store().set_trial_metrics(s.id, 1, R"({"sparc":-1.6})", 3).ok());
  trials = store().list_trials(s.id);
  EXPECT_EQ((*trials)[1].metrics_json, R"({"sparc":-1.6})");
  EXPECT_EQ((*trials)[1].analysis_version, 3);
  EXPECT_EQ(store().set_trial_metrics(s.id, 9, "{}", 1).error().code, "not_found");

  ASSERT_TRUE(sql()
                  .exec("INSERT INTO events (session_id, t_s, kind, state, value, created_at) "
                        "VALUES (" +
                        std::to_string(s.id) +
                        ", 0, 'state_changed', 'running', 0, '2026-12-14T19:30:00Z'), (" +
                        std::to_string(s.id) +
                        ", 1.25, 'force_clamped', NULL, 120.5, '2026-12-14T19:30:01Z')")
                  .ok());
  auto events = store().list_events(s.id);
  ASSERT_TRUE(events.ok()) << events.error().message;
  ASSERT_EQ(events->size(), 2u);
  EXPECT_EQ((*events)[0].kind, engine::SessionEventKind::state_changed);
  EXPECT_EQ((*events)[0].state, SessionState::running);
  EXPECT_EQ((*events)[0].created_at, "2026-12-14T19:30:00Z");
  EXPECT_EQ((*events)[1].kind, engine::SessionEventKind::force_clamped);
  EXPECT_FALSE((*events)[1].state.has_value());
  EXPECT_EQ((*events)[1].t_s, 1.25);
  EXPECT_EQ((*events)[1].value, 120.5);
}

TEST_F(StoreTest, ForEachSampleStreamsInOrder) {
  const auto s = session(patient().id);
  const auto other = session(patient("other").id);
  insert_blocks(s.id, 5, 100);
  insert_blocks(other.id, 2, 10);
  std::int64_t k = 0;
  bool in_order = true;
  auto status = store().for_each_sample(s.id, [&](const engine::Sample& sample) {
    in_order = in_order && same_sample(sample, make_sample(k));
    ++k;
  });
  ASSERT_TRUE(status.ok()) << status.error().message;
  EXPECT_EQ(k, 500);
  EXPECT_TRUE(in_order);
  EXPECT_EQ(*store().count_samples(s.id), 500);
  EXPECT_EQ(*store().count_samples(other.id), 20);

  const auto empty = session(patient("empty").id);
  int calls = 0;
  ASSERT_TRUE(store().for_each_sample(empty.id, [&](const engine::Sample&) { ++calls; }).ok());
  EXPECT_EQ(calls, 0);
}

TEST_F(StoreTest, ForEachSampleAfterPagesThroughTheBlocks) {
  const auto s = session(patient().id);
  insert_blocks(s.id, 5, 100);
  std::int64_t k = 0, after = -1;
  bool in_order = true;
  std::vector<std::int64_t> pages;
  for (;;) {
    auto last = store().for_each_sample_after(s.id, after, 2, [&](const engine::Sample& sample) {
      in_order = in_order && same_sample(sample, make_sample(k));
      ++k;
    });
    ASSERT_TRUE(last.ok()) << last.error().message;
    if (!*last) break;
    after = **last;
    pages.push_back(after);
  }
  EXPECT_EQ(pages, (std::vector<std::int64_t>{1, 3, 4}));
  EXPECT_EQ(k, 500);
  EXPECT_TRUE(in_order);
  EXPECT_EQ(store().for_each_sample_after(999, -1, 2, [](const engine::Sample&) {}).error().code,
            "not_found");
}

TEST_F(StoreTest, ForEachSampleReportsACorruptBlock) {
  const auto s = session(patient().id);
  insert_blocks(s.id, 2, 10);
  ASSERT_TRUE(sql().exec("UPDATE telemetry SET data = x'00112233' WHERE seq = 1").ok());
  int delivered = 0;
  auto status = store().for_each_sample(s.id, [&](const engine::Sample&) { ++delivered; });
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.error().code, "telemetry_corrupt");
  EXPECT_NE(status.error().message.find("block 1"), std::string::npos) << status.error().message;
  EXPECT_EQ(delivered, 10);
}

TEST_F(StoreTest, CountSessionsByState) {
  auto none = store().count_sessions_by_state();
  ASSERT_TRUE(none.ok()) << none.error().message;
  EXPECT_TRUE(none->empty());
  const auto p = patient();
  session(p.id);
  session(p.id);
  const auto running = session(p.id);
  ASSERT_TRUE(store().set_session_state(running.id, SessionState::running).ok());
  auto counts = store().count_sessions_by_state();
  ASSERT_TRUE(counts.ok()) << counts.error().message;
  const std::vector<std::pair<std::string, std::int64_t>> expected = {{"created", 2},
                                                                      {"running", 1}};
  EXPECT_EQ(*counts, expected);
}

TEST_F(StoreTest, MarkRunningSessionsInterrupted) {
  const auto p = patient();
  const auto running = session(p.id);
  const auto paused = session(p.id);
  const auto done = session(p.id);
  const auto fresh = session(p.id);
  ASSERT_TRUE(store().set_session_state(running.id, SessionState::running).ok());
  ASSERT_TRUE(store().set_session_state(paused.id, SessionState::paused).ok());
  ASSERT_TRUE(store().set_session_state(done.id, SessionState::completed).ok());
  insert_blocks(running.id, 3, 100);  // last sample at t = 0.299 s

  auto marked = store().mark_running_sessions_interrupted();
  ASSERT_TRUE(marked.ok()) << marked.error().message;
  EXPECT_EQ(*marked, 2);

  auto r = store().get_session(running.id);
  EXPECT_EQ(r->state, SessionState::interrupted);
  ASSERT_TRUE(r->ended_at.has_value());
  EXPECT_TRUE(is_iso8601_utc(*r->ended_at));
  EXPECT_DOUBLE_EQ(*r->end_t_s, make_sample(299).t_s);
  EXPECT_EQ(store().get_session(paused.id)->state, SessionState::interrupted);
  EXPECT_EQ(*store().get_session(paused.id)->end_t_s, 0.0);
  EXPECT_EQ(store().get_session(done.id)->state, SessionState::completed);
  EXPECT_EQ(store().get_session(fresh.id)->state, SessionState::created);

  auto events = store().list_events(running.id);
  ASSERT_EQ(events->size(), 1u);
  EXPECT_EQ((*events)[0].kind, engine::SessionEventKind::state_changed);
  EXPECT_EQ((*events)[0].state, SessionState::interrupted);
  EXPECT_DOUBLE_EQ((*events)[0].t_s, make_sample(299).t_s);
  EXPECT_EQ(*store().count_samples(running.id), 300);  // telemetry kept

  auto again = store().mark_running_sessions_interrupted();
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(*again, 0);
  EXPECT_EQ(store().list_events(running.id)->size(), 1u);
}

TEST_F(StoreTest, TwoStoresSeeEachOther) {
  auto second = Store::open(dir_.file("bead.db"));
  ASSERT_TRUE(second.ok());
  const auto p = patient();
  auto got = second->get_patient(p.id);
  ASSERT_TRUE(got.ok());
  EXPECT_EQ(got->display_name, p.display_name);
}

// ---- issue 9: editing, disabling and finding patients; saved plans; a trial's samples ------

TEST_F(StoreTest, UpdatePatientChangesOnlyTheGivenFields) {
  const auto p = patient();
  PatientUpdate u;
  u.notes = "new notes";
  auto changed = store().update_patient(p.id, u);
  ASSERT_TRUE(changed.ok()) << changed.error().message;
  EXPECT_EQ(changed->notes, "new notes");
  EXPECT_EQ(changed->display_name, "P-014");
  EXPECT_EQ(changed->birth_year, 1958);
  EXPECT_EQ(changed->affected_side, "left");
  EXPECT_EQ(changed->created_at, p.created_at);

  PatientUpdate v;
  v.display_name = "P-015";
  v.birth_year = std::optional<int>();  // cleared
  v.affected_side = "both";
  changed = store().update_patient(p.id, v);
  ASSERT_TRUE(changed.ok());
  EXPECT_EQ(changed->display_name, "P-015");
  EXPECT_FALSE(changed->birth_year.has_value());
  EXPECT_EQ(changed->affected_side, "both");
  EXPECT_EQ(changed->notes, "new notes");
  EXPECT_EQ(store().get_patient(p.id)->display_name, "P-015");

  PatientUpdate year;
  year.birth_year = 1960;
  EXPECT_EQ(store().update_patient(p.id, year)->birth_year, 1960);
}

TEST_F(StoreTest, UpdatePatientRefusesABadSideAndAnUnknownPatient) {
  const auto p = patient();
  PatientUpdate bad;
  bad.affected_side = "up";
  auto refused = store().update_patient(p.id, bad);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.error().field, "affected_side");
  EXPECT_EQ(store().get_patient(p.id)->affected_side, "left");
  PatientUpdate u;
  u.notes = "x";
  auto missing = store().update_patient(999, u);
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().code, "not_found");
}

TEST_F(StoreTest, DisableKeepsTheFirstStampAndEnableClearsIt) {
  const auto p = patient();
  EXPECT_FALSE(p.disabled_at.has_value());
  auto disabled = store().set_patient_disabled(p.id, true);
  ASSERT_TRUE(disabled.ok()) << disabled.error().message;
  ASSERT_TRUE(disabled->disabled_at.has_value());
  EXPECT_TRUE(is_iso8601_utc(*disabled->disabled_at));
  ASSERT_TRUE(sql().exec("UPDATE patients SET disabled_at = '2026-01-01T00:00:00Z'").ok());
  EXPECT_EQ(store().set_patient_disabled(p.id, true)->disabled_at, "2026-01-01T00:00:00Z");
  auto enabled = store().set_patient_disabled(p.id, false);
  ASSERT_TRUE(enabled.ok());
  EXPECT_FALSE(enabled->disabled_at.has_value());
  EXPECT_FALSE(store().get_patient(p.id)->disabled_at.has_value());
  EXPECT_EQ(store().set_patient_disabled(999, true).error().code, "not_found");
}

TEST_F(StoreTest, ListPatientsFiltersByOwnerTextAndDisabled) {
  ASSERT_TRUE(sql()
                  .exec("INSERT INTO users (id, username, role, password_hash) VALUES "
                        "(1, 'ann', 'therapist', '$argon2id$x'), "
                        "(2, 'bob', 'therapist', '$argon2id$x')")
                  .ok());
  auto add = [&](const std::string& name, const std::string& notes, std::int64_t owner) {
    NewPatient p;
    p.display_name = name;
    p.notes = notes;
    p.owner_id = owner;
    return store().create_patient(p)->id;
  };
  const auto jansen = add("Jansen", "left MCA", 1);
  const auto percent = add("100% Smith", "", 1);
  const auto under = add("a_b", "follow-up", 1);
  const auto other = add("Jansen too", "", 2);
  const auto disabled = add("Old jansen", "", 1);
  ASSERT_TRUE(store().set_patient_disabled(disabled, true).ok());

  auto ids = [&](const PatientFilter& f) {
    std::vector<std::int64_t> out;
    auto list = store().list_patients(f);
    EXPECT_TRUE(list.ok()) << list.error().message;
    if (list.ok())
      for (const auto& p : *list) out.push_back(p.id);
    return out;
  };
  using Ids = std::vector<std::int64_t>;
  EXPECT_EQ(ids({}), (Ids{disabled, other, under, percent, jansen}));
  EXPECT_EQ(ids({1, "", true}), (Ids{disabled, under, percent, jansen}));
  EXPECT_EQ(ids({1, "", false}), (Ids{under, percent, jansen}));
  // Case-insensitive, in the name or the notes; '%' and '_' are literal characters.
  EXPECT_EQ(ids({1, "JANSEN", true}), (Ids{disabled, jansen}));
  EXPECT_EQ(ids({1, "jansen", false}), (Ids{jansen}));
  EXPECT_EQ(ids({std::nullopt, "jansen", false}), (Ids{other, jansen}));
  EXPECT_EQ(ids({1, "mca", false}), (Ids{jansen}));
  EXPECT_EQ(ids({1, "%", false}), (Ids{percent}));
  EXPECT_EQ(ids({1, "_", false}), (Ids{under}));
  EXPECT_EQ(ids({1, "a_b", false}), (Ids{under}));
  EXPECT_EQ(ids({1, "\\", false}), Ids{});
  EXPECT_EQ(ids({1, "nobody", false}), Ids{});
}

TEST_F(StoreTest, SavedPlansAreListedNewestFirstAndNamedOnly) {
  const auto p = patient();
  const auto q = patient("Q");
  session(p.id);  // its plan is unnamed
  auto first = store().create_plan(NewPlan{p.id, "Reach A", R"({"exercises":[1]})"});
  ASSERT_TRUE(first.ok()) << first.error().message;
  EXPECT_EQ(first->name, "Reach A");
  EXPECT_EQ(first->patient_id, p.id);
  EXPECT_TRUE(is_iso8601_utc(first->created_at));
  const auto second = store().create_plan(NewPlan{p.id, "Reach B", R"({"exercises":[2]})"});
  ASSERT_TRUE(store().create_plan(NewPlan{q.id, "Q's", "{}"}).ok());

  auto list = store().list_plans(p.id);
  ASSERT_TRUE(list.ok()) << list.error().message;
  ASSERT_EQ(list->size(), 2u);
  EXPECT_EQ((*list)[0].id, second->id);
  EXPECT_EQ((*list)[1].id, first->id);
  EXPECT_EQ((*list)[1].spec_json, R"({"exercises":[1]})");

  auto got = store().get_plan(first->id);
  ASSERT_TRUE(got.ok());
  EXPECT_EQ(got->name, "Reach A");
  EXPECT_EQ(store().get_plan(999).error().code, "not_found");
  EXPECT_EQ(store().list_plans(999).error().field, "patient_id");
  auto orphan = store().create_plan(NewPlan{999, "x", "{}"});
  ASSERT_FALSE(orphan.ok());
  EXPECT_EQ(orphan.error().field, "patient_id");
  // The name is 1..100 characters (the last line: the API checks it first).
  EXPECT_FALSE(store().create_plan(NewPlan{p.id, "", "{}"}).ok());
  EXPECT_FALSE(store().create_plan(NewPlan{p.id, std::string(101, 'x'), "{}"}).ok());
}

TEST_F(StoreTest, ASessionRunsASavedPlanOfItsPatientWithoutCopyingIt) {
  const auto p = patient();
  const auto q = patient("Q");
  const auto plan = store().create_plan(NewPlan{p.id, "Saved", R"({"exercises":["saved"]})"});
  const std::int64_t plans_before = count("plans");
  NewSession n;
  n.patient_id = p.id;
  n.plan_id = plan->id;
  n.plan_json = "ignored";
  n.pacing = "fast";
  auto s = store().create_session(n);
  ASSERT_TRUE(s.ok()) << s.error().message;
  EXPECT_EQ(s->plan_id, plan->id);
  EXPECT_EQ(s->plan_name, "Saved");
  EXPECT_EQ(s->plan_json, R"({"exercises":["saved"]})");
  EXPECT_EQ(count("plans"), plans_before);
  EXPECT_FALSE(session(p.id).plan_name.has_value());  // an inline plan is unnamed

  const std::int64_t sessions_before = count("sessions");
  n.patient_id = q.id;  // another patient's plan
  auto refused = store().create_session(n);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.error().code, "not_found");
  EXPECT_EQ(refused.error().field, "plan_id");
  n.plan_id = 999;
  EXPECT_EQ(store().create_session(n).error().field, "plan_id");
  EXPECT_EQ(count("sessions"), sessions_before);
}

TEST_F(StoreTest, ForEachSampleBetweenReadsOnlyTheBlocksOfTheSpan) {
  const auto s = session(patient().id);
  insert_blocks(s.id, 10, 100);  // t = 0 .. 0.999 s, blocks of 0.1 s
  auto span = [&](double from, double to) {
    std::vector<double> t;
    auto status = store().for_each_sample_between(
        s.id, from, to, [&](const engine::Sample& sample) { t.push_back(sample.t_s); });
    EXPECT_TRUE(status.ok()) << status.error().message;
    return t;
  };
  auto t = span(0.25, 0.45);  // blocks 2..4
  ASSERT_EQ(t.size(), 300u);
  EXPECT_DOUBLE_EQ(t.front(), 0.2);
  EXPECT_DOUBLE_EQ(t.back(), 0.499);
  EXPECT_TRUE(std::is_sorted(t.begin(), t.end()));
  t = span(-1.0, 0.05);  // before the first block: from the first
  ASSERT_EQ(t.size(), 100u);
  EXPECT_EQ(t.front(), 0.0);
  EXPECT_EQ(span(0.95, 5.0).size(), 100u);  // the last block
  EXPECT_TRUE(span(-2.0, -1.0).empty());
  EXPECT_EQ(span(0.0, 1.0).size(), 1000u);
  EXPECT_EQ(
      store().for_each_sample_between(999, 0.0, 1.0, [](const engine::Sample&) {}).error().code,
      "not_found");
}

TEST_F(StoreTest, APatientsRecordKeepsDiagnosisOnsetAndDominantHand) {
  NewPatient p;
  p.display_name = "P-020";
  p.diagnosis = "Ischaemic stroke, left MCA";
  p.onset_date = "2026-03-14";
  p.dominant_hand = "right";
  auto created = store().create_patient(p);
  ASSERT_TRUE(created.ok()) << created.error().message;
  auto read = store().get_patient(created->id);
  EXPECT_EQ(read->diagnosis, "Ischaemic stroke, left MCA");
  EXPECT_EQ(read->onset_date, std::optional<std::string>("2026-03-14"));
  EXPECT_EQ(read->dominant_hand, "right");

  PatientUpdate clear;
  clear.onset_date = std::optional<std::string>();  // cleared
  auto cleared = store().update_patient(created->id, clear);
  ASSERT_TRUE(cleared.ok()) << cleared.error().message;
  EXPECT_EQ(cleared->onset_date, std::nullopt);
  EXPECT_EQ(cleared->diagnosis, "Ischaemic stroke, left MCA");  // kept

  PatientUpdate bad;
  bad.dominant_hand = "both";
  auto refused = store().update_patient(created->id, bad);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.error().field, "dominant_hand");
  EXPECT_EQ(store().get_patient(created->id)->dominant_hand, "right");
}

TEST_F(StoreTest, ASessionsHistoryCountsItsReachesAndKeepsWhoRanItAndItsNotes) {
  ASSERT_TRUE(sql()
                  .exec("INSERT INTO users (id, username, role, password_hash) VALUES "
                        "(3, 'ann', 'therapist', '$argon2id$x')")
                  .ok());
  NewSession n;
  n.patient_id = patient().id;
  n.plan_json = R"({"exercises":[]})";
  n.pacing = "fast";
  n.created_by = 3;
  auto s = store().create_session(n);
  ASSERT_TRUE(s.ok()) << s.error().message;
  EXPECT_EQ(s->created_by_username, std::optional<std::string>("ann"));
  EXPECT_EQ(s->reaches_done, 0);
  EXPECT_EQ(s->mean_assistance_ratio, std::nullopt);
  // Reached, timed out, a return, and one cut short by the stop.
  const std::string id = std::to_string(s->id);
  const auto trial = [&](int idx, int is_return, const char* outcome, const char* metrics) {
    return "(" + id + ", " + std::to_string(idx) + ", 0, 0, " + std::to_string(is_return) +
           ", 0, 0, 0, 0.1, 0, 0, 0, 1, 1, 1, 0, 0, 0, 0, 1, '" + outcome + "', '" + metrics + "')";
  };
  ASSERT_TRUE(sql()
                  .exec("INSERT INTO trials (session_id, idx, exercise_index, repetition, "
                        "is_return, from_x, from_y, from_z, target_x, target_y, target_z, start_s, "
                        "end_s, planned_duration_s, movement_time_s, rms_hand_bead_m, "
                        "max_hand_bead_m, endpoint_error_m, peak_speed_m_per_s, completed, "
                        "outcome, metrics_json) VALUES " +
                        trial(0, 0, "reached", R"({"assistance_ratio":0.2})") + ", " +
                        trial(1, 1, "reached", R"({"assistance_ratio":0.9})") + ", " +
                        trial(2, 0, "timed_out", R"({"assistance_ratio":0.4})") + ", " +
                        trial(3, 0, "aborted", R"({"assistance_ratio":1.0})"))
                  .ok());
  SessionStateUpdate ended;
  ended.active_s = 41.5;
  ASSERT_TRUE(store().set_session_state(s->id, SessionState::stopped, ended).ok());
  auto noted = store().set_session_notes(s->id, "tired after 10 min");
  ASSERT_TRUE(noted.ok()) << noted.error().message;
  EXPECT_EQ(noted->notes, "tired after 10 min");
  EXPECT_EQ(noted->active_s, std::optional<double>(41.5));
  EXPECT_EQ(noted->reaches_done, 2);
  EXPECT_EQ(noted->reaches_reached, 1);
  ASSERT_TRUE(noted->mean_assistance_ratio.has_value());
  EXPECT_DOUBLE_EQ(*noted->mean_assistance_ratio, 0.3);
  EXPECT_EQ(store().set_session_notes(9999, "x").error().code, "not_found");
}

}  // namespace
}  // namespace bead::db
