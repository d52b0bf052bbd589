#pragma once

// A database file with one recorded session, written the way the server writes it (Store for
// the patient and session, RecordingWriter for samples, trials and events), for the tests of
// the exports and reports.

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "db/recording_writer.hpp"
#include "db/store.hpp"
#include "server/json/plan_json.hpp"
#include "tests/unit/db/test_support.hpp"

namespace bead::server::testing {

struct StoredSession {
  db::testing::TempDir dir;
  std::string db_path = dir.file("bead.db");
  std::int64_t patient_id = 0;
  std::int64_t session_id = 0;
  std::vector<engine::Sample> samples;

  // `samples` at 1 kHz (db::testing::make_sample), two trials, and events incl. a safety one.
  explicit StoredSession(std::int64_t sample_count = 2'500,
                         const std::string& patient_name = "Ann <b>Example</b> & co") {
    auto store = db::Store::open(db_path);
    EXPECT_TRUE(store.ok());
    db::NewPatient p;
    p.display_name = patient_name;
    p.affected_side = "left";
    patient_id = store->create_patient(p)->id;
    db::NewSession s;
    s.patient_id = patient_id;
    s.plan_json = demo_plan_json().dump();
    s.pacing = "fast";
    s.trials_total = 8;
    session_id = store->create_session(s)->id;

    db::RecordingWriter writer(db_path);
    for (std::int64_t k = 0; k < sample_count; ++k) samples.push_back(db::testing::make_sample(k));
    writer.submit_event(session_id,
                        engine::SessionEvent{0.0, engine::SessionEventKind::state_changed,
                                             engine::SessionState::running, 0.0});
    writer.submit_samples(session_id, samples);
    for (int i = 0; i < 2; ++i) {
      engine::TrialRecord t;
      t.index = i;
      t.start_s = i * 1.0;
      t.end_s = i * 1.0 + 0.9;
      t.movement_time_s = 0.8;
      writer.submit_trial(session_id, t,
                          i == 0 ? R"({"analysis_version":1,"movement_time_s":0.8,"sparc":-1.5,)"
                                   R"("min_jerk_fit":{"adequate":true}})"
                                 : R"({"analysis_version":1,"error":"no movement found, \"x\""})",
                          1);
    }
    writer.submit_event(session_id,
                        engine::SessionEvent{1.25, engine::SessionEventKind::force_clamped,
                                             engine::SessionState::running, 120.5});
    writer.submit_event(session_id,
                        engine::SessionEvent{2.5, engine::SessionEventKind::state_changed,
                                             engine::SessionState::completed, 0.0});
    writer.finish_session(session_id);
    EXPECT_TRUE(writer.flush().ok());
  }
};

}  // namespace bead::server::testing
