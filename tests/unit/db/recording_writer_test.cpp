#include "db/recording_writer.hpp"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <iostream>
#include <thread>

#include "allocation_counter.hpp"
#include "db/statement.hpp"
#include "db/store.hpp"
#include "db/telemetry_codec.hpp"
#include "tests/unit/db/test_support.hpp"

namespace bead::db {
namespace {

using engine::Sample;
using engine::SessionEvent;
using engine::SessionEventKind;
using engine::SessionState;
using testing::make_sample;
using testing::same_sample;
using testing::TempDir;

class RecordingWriterTest : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = dir_.file("bead.db");
    auto opened = Store::open(path_);
    ASSERT_TRUE(opened.ok()) << opened.error().message;
    store_.emplace(std::move(opened.value()));
    patient_id_ = store_
                      ->create_patient(NewPatient{"P-1", 1960, "right", "", std::nullopt, "",
                                                  std::nullopt, "unknown"})
                      ->id;
  }

  std::int64_t new_session() {
    NewSession s;
    s.patient_id = patient_id_;
    s.plan_json = "{}";
    s.pacing = "fast";
    auto created = store_->create_session(s);
    EXPECT_TRUE(created.ok());
    return created->id;
  }

  std::vector<Sample> read_samples(std::int64_t session_id) {
    std::vector<Sample> out;
    auto status = store_->for_each_sample(session_id, [&](const Sample& s) { out.push_back(s); });
    EXPECT_TRUE(status.ok()) << status.error().message;
    return out;
  }

  // (seq, sample_count) of every telemetry row of a session.
  std::vector<std::pair<std::int64_t, std::int64_t>> blocks(std::int64_t session_id) {
    std::vector<std::pair<std::int64_t, std::int64_t>> out;
    auto stmt = store_->database().connection().prepare(
        "SELECT seq, sample_count FROM telemetry WHERE session_id = ?1 ORDER BY seq");
    stmt->bind_int64(1, session_id);
    while (*stmt->step()) out.emplace_back(stmt->column_int64(0), stmt->column_int64(1));
    return out;
  }

  static void expect_samples(const std::vector<Sample>& got, std::int64_t first,
                             std::int64_t count) {
    ASSERT_EQ(static_cast<std::int64_t>(got.size()), count);
    for (std::int64_t k = 0; k < count; ++k) {
      if (!same_sample(got[static_cast<std::size_t>(k)], make_sample(first + k))) {
        ADD_FAILURE() << "sample " << k << " differs";
        return;
      }
    }
  }

  TempDir dir_;
  std::string path_;
  std::optional<Store> store_;
  std::int64_t patient_id_ = 0;
};

SessionEvent state_event(double t_s, SessionState state) {
  SessionEvent e;
  e.t_s = t_s;
  e.kind = SessionEventKind::state_changed;
  e.state = state;
  return e;
}

TEST_F(RecordingWriterTest, TenSecondsAtOneKilohertzInBursts) {
  const auto session = new_session();
  std::vector<Sample> samples;
  for (int k = 0; k < 10'000; ++k) samples.push_back(make_sample(k));
  RecordingWriter writer(path_);
  ASSERT_TRUE(writer.open_status().ok());
  std::size_t at = 0;
  for (std::size_t burst = 1; at < samples.size(); burst = burst % 97 + 13) {
    const std::size_t n = std::min(burst, samples.size() - at);
    ASSERT_TRUE(writer.submit_samples(session, std::span(samples).subspan(at, n)));
    at += n;
  }
  auto flushed = writer.flush();
  ASSERT_TRUE(flushed.ok()) << flushed.error().message;
  EXPECT_EQ(writer.queued_samples(), 0u);
  EXPECT_EQ(writer.overflow_count(), 0u);

  expect_samples(read_samples(session), 0, 10'000);
  const auto rows = blocks(session);
  std::int64_t total = 0;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(rows[i].first, static_cast<std::int64_t>(i));  // seq 0, 1, 2, ...
    EXPECT_LE(rows[i].second, 100);
    total += rows[i].second;
  }
  EXPECT_EQ(total, 10'000);
  EXPECT_GE(rows.size(), 100u);
  const auto stats = writer.stats();
  EXPECT_EQ(stats.committed_samples, 10'000u);
  EXPECT_EQ(stats.committed_blocks, rows.size());
  EXPECT_EQ(stats.rejected_items, 0u);
}

TEST_F(RecordingWriterTest, BlocksOfSamplesPerChunkAndPartialBlocks) {
  const auto session = new_session();
  RecorderConfig config;
  config.batch_interval_ms = 60'000;  // only flush/finish_session write here
  RecordingWriter writer(path_, config);
  std::vector<Sample> samples;
  for (int k = 0; k < 280; ++k) samples.push_back(make_sample(k));
  ASSERT_TRUE(writer.submit_samples(session, std::span(samples).first(250)));
  EXPECT_EQ(writer.queued_samples(), 250u);
  ASSERT_TRUE(writer.flush().ok());
  EXPECT_EQ(blocks(session),
            (std::vector<std::pair<std::int64_t, std::int64_t>>{{0, 100}, {1, 100}, {2, 50}}));
  ASSERT_TRUE(writer.submit_samples(session, std::span(samples).subspan(250)));
  writer.finish_session(session);
  ASSERT_TRUE(writer.flush().ok());
  EXPECT_EQ(blocks(session).back(), (std::pair<std::int64_t, std::int64_t>{3, 30}));
  expect_samples(read_samples(session), 0, 280);
}

TEST_F(RecordingWriterTest, APartialBlockIsWrittenByTheNextBatch) {
  const auto session = new_session();
  RecorderConfig config;
  config.batch_interval_ms = 20;
  RecordingWriter writer(path_, config);
  const std::vector<Sample> few = {make_sample(0), make_sample(1), make_sample(2)};
  ASSERT_TRUE(writer.submit_samples(session, few));
  // No flush: a paused session sends nothing more, and the partial block must not wait.
  for (int i = 0; i < 200 && writer.queued_samples() != 0; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_EQ(writer.queued_samples(), 0u);
  expect_samples(read_samples(session), 0, 3);
}

TEST_F(RecordingWriterTest, EventsUpdateTheSession) {
  const auto session = new_session();
  RecordingWriter writer(path_);
  writer.submit_event(session, state_event(0.0, SessionState::running));
  ASSERT_TRUE(writer.flush().ok());
  auto s = store_->get_session(session);
  EXPECT_EQ(s->state, SessionState::running);
  ASSERT_TRUE(s->started_at.has_value());
  EXPECT_FALSE(s->ended_at.has_value());

  // started_at is kept when the session enters running again.
  ASSERT_TRUE(store_->database()
                  .connection()
                  .exec("UPDATE sessions SET started_at = '2000-01-01T00:00:00Z'")
                  .ok());
  writer.submit_event(session, state_event(3.0, SessionState::paused));
  writer.submit_event(session, state_event(4.0, SessionState::running));
  SessionEvent clamp;
  clamp.t_s = 5.5;
  clamp.kind = SessionEventKind::force_clamped;
  clamp.value = 130.0;
  writer.submit_event(session, clamp);
  ASSERT_TRUE(writer.flush().ok());
  s = store_->get_session(session);
  EXPECT_EQ(s->state, SessionState::running);
  EXPECT_EQ(s->started_at, "2000-01-01T00:00:00Z");

  writer.submit_event(session, state_event(12.5, SessionState::completed));
  ASSERT_TRUE(writer.flush().ok());
  s = store_->get_session(session);
  EXPECT_EQ(s->state, SessionState::completed);
  ASSERT_TRUE(s->ended_at.has_value());
  EXPECT_EQ(s->end_t_s, 12.5);

  auto events = store_->list_events(session);
  ASSERT_TRUE(events.ok());
  ASSERT_EQ(events->size(), 5u);
  EXPECT_EQ((*events)[1].state, SessionState::paused);
  EXPECT_EQ((*events)[3].kind, SessionEventKind::force_clamped);
  EXPECT_FALSE((*events)[3].state.has_value());
  EXPECT_EQ((*events)[3].value, 130.0);
  EXPECT_EQ((*events)[4].t_s, 12.5);
  EXPECT_EQ(writer.stats().committed_events, 5u);
}

TEST_F(RecordingWriterTest, Trials) {
  const auto session = new_session();
  RecordingWriter writer(path_);
  for (int i = 0; i < 3; ++i) {
    engine::TrialRecord t;
    t.index = i;
    t.exercise_index = 0;
    t.repetition = i / 2;
    t.is_return = i % 2 == 1;
    t.from = {0.01 * i, 0.0, 0.0};
    t.target = {0.12, 0.01 * i, -0.05};
    t.start_s = 0.5 + 2.0 * i;
    t.end_s = 2.0 + 2.0 * i;
    t.planned_duration_s = 1.5;
    t.movement_time_s = 1.43;
    t.rms_hand_bead_m = 0.0011;
    t.max_hand_bead_m = 0.002;
    t.endpoint_error_m = 0.0004;
    t.peak_speed_m_per_s = 0.15 + i;
    t.completed = i != 2;
    writer.submit_trial(session, t);
  }
  ASSERT_TRUE(writer.flush().ok());
  auto trials = store_->list_trials(session);
  ASSERT_TRUE(trials.ok());
  ASSERT_EQ(trials->size(), 3u);
  EXPECT_TRUE((*trials)[1].trial.is_return);
  EXPECT_EQ((*trials)[2].trial.target, Eigen::Vector3d(0.12, 0.02, -0.05));
  EXPECT_EQ((*trials)[2].trial.start_s, 4.5);
  EXPECT_EQ((*trials)[2].trial.peak_speed_m_per_s, 2.15);
  EXPECT_FALSE((*trials)[2].trial.completed);
  EXPECT_EQ(store_->get_session(session)->trials_completed, 2);

  // The same index again is refused by the primary key, reported by flush, the first kept.
  engine::TrialRecord again;
  again.index = 1;
  writer.submit_trial(session, again);
  auto flushed = writer.flush();
  ASSERT_FALSE(flushed.ok());
  EXPECT_EQ(flushed.error().code, "db_constraint");
  EXPECT_TRUE(store_->list_trials(session)->at(1).trial.is_return);
  EXPECT_EQ(writer.stats().rejected_items, 1u);
  EXPECT_TRUE(writer.flush().ok());  // reported once
}

TEST_F(RecordingWriterTest, OverflowIsCountedAndSubmitNeverWaitsOnTheDisk) {
  const auto session = new_session();
  RecorderConfig config;
  config.max_queued_samples = 500;
  config.batch_interval_ms = 10;
  config.open_options.busy_timeout_ms = 20;
  RecordingWriter writer(path_, config);

  // Another connection holds the write lock: the writer cannot commit.
  auto blocker = Database::open(path_);
  ASSERT_TRUE(blocker.ok());
  ASSERT_TRUE(blocker->connection().exec("BEGIN IMMEDIATE").ok());

  std::vector<Sample> samples;
  for (int k = 0; k < 1000; ++k) samples.push_back(make_sample(k));
  int accepted = 0;
  for (int burst = 0; burst < 10; ++burst) {
    if (writer.submit_samples(session, std::span(samples).subspan(burst * 100, 100))) ++accepted;
  }
  EXPECT_EQ(accepted, 5);
  EXPECT_EQ(writer.overflow_count(), 500u);
  EXPECT_EQ(writer.queued_samples(), 500u);

  auto blocked = writer.flush();
  ASSERT_FALSE(blocked.ok());
  EXPECT_EQ(blocked.error().code, "db_busy") << blocked.error().message;
  EXPECT_EQ(writer.queued_samples(), 500u);  // kept for the retry
  EXPECT_GE(writer.stats().failed_batches, 1u);

  ASSERT_TRUE(blocker->connection().exec("ROLLBACK").ok());
  auto flushed = writer.flush();
  ASSERT_TRUE(flushed.ok()) << flushed.error().message;
  EXPECT_EQ(writer.queued_samples(), 0u);
  expect_samples(read_samples(session), 0, 500);

  // The gap is recorded: one telemetry_overflow event for the run of dropped samples.
  auto events = store_->list_events(session);
  ASSERT_EQ(events->size(), 1u);
  EXPECT_EQ((*events)[0].kind, SessionEventKind::telemetry_overflow);
  EXPECT_EQ((*events)[0].t_s, make_sample(500).t_s);
  EXPECT_EQ((*events)[0].value, 500.0);
  EXPECT_EQ(writer.stats().overflow_samples, 500u);

  // With room again, submissions are accepted.
  EXPECT_TRUE(writer.submit_samples(session, std::span(samples).subspan(500, 100)));
}

TEST_F(RecordingWriterTest, UncommittedForTellsHowLongTheOldestDataHasWaited) {
  const auto session = new_session();
  RecorderConfig config;
  config.batch_interval_ms = 10;
  config.open_options.busy_timeout_ms = 20;
  RecordingWriter writer(path_, config);
  EXPECT_FALSE(writer.uncommitted_for()) << "nothing waits";

  auto blocker = Database::open(path_);
  ASSERT_TRUE(blocker.ok());
  ASSERT_TRUE(blocker->connection().exec("BEGIN IMMEDIATE").ok());
  std::vector<Sample> samples;
  for (int k = 0; k < 100; ++k) samples.push_back(make_sample(k));
  ASSERT_TRUE(writer.submit_samples(session, samples));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const auto waited = writer.uncommitted_for();
  ASSERT_TRUE(waited) << "the batch cannot be committed";
  EXPECT_GE(*waited, std::chrono::milliseconds(200));

  ASSERT_TRUE(blocker->connection().exec("ROLLBACK").ok());
  ASSERT_TRUE(writer.flush().ok());
  EXPECT_FALSE(writer.uncommitted_for()) << "committed: nothing waits any more";
  expect_samples(read_samples(session), 0, 100);
}

TEST_F(RecordingWriterTest, UnknownSessionIsRejectedWithoutLosingOthers) {
  const auto session = new_session();
  RecordingWriter writer(path_);
  std::vector<Sample> samples;
  for (int k = 0; k < 150; ++k) samples.push_back(make_sample(k));
  ASSERT_TRUE(writer.submit_samples(9999, samples));
  ASSERT_TRUE(writer.submit_samples(session, samples));
  writer.submit_event(9999, state_event(0, SessionState::running));
  auto flushed = writer.flush();
  ASSERT_FALSE(flushed.ok());
  EXPECT_EQ(flushed.error().code, "db_foreign_key");
  EXPECT_NE(flushed.error().message.find("9999"), std::string::npos) << flushed.error().message;
  expect_samples(read_samples(session), 0, 150);
  const auto stats = writer.stats();
  EXPECT_EQ(stats.rejected_samples, 150u);
  EXPECT_EQ(stats.rejected_items, 3u);  // two blocks and the event
  EXPECT_EQ(writer.queued_samples(), 0u);
  ASSERT_TRUE(writer.last_error().has_value());
}

TEST_F(RecordingWriterTest, DestructorFlushes) {
  const auto session = new_session();
  {
    RecorderConfig config;
    config.batch_interval_ms = 60'000;
    RecordingWriter writer(path_, config);
    std::vector<Sample> samples;
    for (int k = 0; k < 250; ++k) samples.push_back(make_sample(k));
    ASSERT_TRUE(writer.submit_samples(session, samples));
    writer.submit_event(session, state_event(0.249, SessionState::stopped));
  }
  expect_samples(read_samples(session), 0, 250);
  EXPECT_EQ(store_->get_session(session)->state, SessionState::stopped);
}

TEST_F(RecordingWriterTest, SeqContinuesAcrossWriters) {
  const auto session = new_session();
  std::vector<Sample> samples;
  for (int k = 0; k < 350; ++k) samples.push_back(make_sample(k));
  {
    RecordingWriter writer(path_);
    ASSERT_TRUE(writer.submit_samples(session, std::span(samples).first(250)));
    writer.finish_session(session);
  }
  {
    RecordingWriter writer(path_);
    ASSERT_TRUE(writer.submit_samples(session, std::span(samples).subspan(250)));
  }
  const auto rows = blocks(session);
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_EQ(rows[3], (std::pair<std::int64_t, std::int64_t>{3, 100}));
  expect_samples(read_samples(session), 0, 350);
}

TEST_F(RecordingWriterTest, InterleavedSessions) {
  std::vector<std::int64_t> sessions;
  for (int i = 0; i < 4; ++i) sessions.push_back(new_session());
  RecorderConfig config;
  config.batch_interval_ms = 5;
  RecordingWriter writer(path_, config);
  for (int k = 0; k < 3000; k += 25) {
    for (std::size_t i = 0; i < sessions.size(); ++i) {
      std::vector<Sample> burst;
      for (int j = 0; j < 25; ++j)
        burst.push_back(make_sample(k + j + 100'000 * static_cast<int>(i)));
      ASSERT_TRUE(writer.submit_samples(sessions[i], burst));
    }
    if (k % 500 == 0) std::this_thread::sleep_for(std::chrono::milliseconds(3));
  }
  for (auto s : sessions) writer.finish_session(s);
  ASSERT_TRUE(writer.flush().ok());
  for (std::size_t i = 0; i < sessions.size(); ++i) {
    expect_samples(read_samples(sessions[i]), 100'000 * static_cast<int>(i), 3000);
  }
}

TEST_F(RecordingWriterTest, ABacklogStartsTheBatchBeforeTheInterval) {
  const auto session = new_session();
  RecorderConfig config;
  config.batch_interval_ms = 60'000;
  config.max_queued_samples = 64 * 200;  // a batch starts once 200 samples wait
  RecordingWriter writer(path_, config);
  std::vector<Sample> samples;
  for (int k = 0; k < 300; ++k) samples.push_back(make_sample(k));
  ASSERT_TRUE(writer.submit_samples(session, std::span(samples).first(150)));
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_EQ(writer.stats().committed_batches, 0u) << "150 samples are no backlog";
  ASSERT_TRUE(writer.submit_samples(session, std::span(samples).subspan(150)));
  for (int i = 0; i < 500 && writer.stats().committed_samples < 300; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  // Three whole blocks without a flush; nothing waits for the minute-long interval.
  EXPECT_EQ(writer.stats().committed_samples, 300u);
  EXPECT_EQ(writer.stats().committed_batches, 1u);
  expect_samples(read_samples(session), 0, 300);
}

TEST_F(RecordingWriterTest, AFailedBatchIsRetriedAtTheIntervalEvenWithABacklog) {
  const auto session = new_session();
  RecorderConfig config;
  config.batch_interval_ms = 100;
  config.max_queued_samples = 64 * 100;  // a backlog at 100 samples
  config.open_options.busy_timeout_ms = 5;
  RecordingWriter writer(path_, config);
  auto blocker = Database::open(path_);
  ASSERT_TRUE(blocker.ok());
  ASSERT_TRUE(blocker->connection().exec("BEGIN IMMEDIATE").ok());
  std::vector<Sample> samples;
  for (int k = 0; k < 5000; ++k) samples.push_back(make_sample(k));
  // A backlog builds up again and again while the database is locked for ~0.5 s.
  for (int k = 0; k < 5000; k += 100) {
    ASSERT_TRUE(writer.submit_samples(session, std::span(samples).subspan(k, 100)));
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  const auto failed = writer.stats().failed_batches;
  EXPECT_GE(failed, 1u);
  EXPECT_LE(failed, 10u) << "retried on every backlog instead of once per interval";
  ASSERT_TRUE(blocker->connection().exec("ROLLBACK").ok());
  ASSERT_TRUE(writer.flush().ok());
  expect_samples(read_samples(session), 0, 5000);
}

TEST_F(RecordingWriterTest, InterleavedPiecesShareOneBufferPerSession) {
  // The pump submits a few samples of each session in turn; each session's pieces go into that
  // session's buffer instead of a fresh buffer per piece.
  std::vector<std::int64_t> sessions;
  for (int i = 0; i < 8; ++i) sessions.push_back(new_session());
  RecorderConfig config;
  config.batch_interval_ms = 60'000;  // nothing is taken from the queue before the flush
  RecordingWriter writer(path_, config);
  std::vector<std::vector<Sample>> data(sessions.size());
  for (std::size_t i = 0; i < sessions.size(); ++i) {
    for (int k = 0; k < 1000; ++k) data[i].push_back(make_sample(k + 10'000 * static_cast<int>(i)));
  }
  long allocations = 0;
  {
    const bead::testing::ScopedAllocationCount count;
    for (std::size_t first = 0; first < 1000; first += 10) {
      for (std::size_t i = 0; i < sessions.size(); ++i) {
        ASSERT_TRUE(writer.submit_samples(sessions[i], std::span(data[i]).subspan(first, 10)));
      }
    }
    allocations = count.count();
  }
  // 800 submissions: a buffer, a queue slot and a map entry per session, not per submission.
  EXPECT_LE(allocations, 64) << allocations << " allocations";
  EXPECT_EQ(writer.queued_samples(), 8'000u);
  ASSERT_TRUE(writer.flush().ok());
  for (std::size_t i = 0; i < sessions.size(); ++i) {
    expect_samples(read_samples(sessions[i]), 10'000 * static_cast<int>(i), 1000);
    EXPECT_EQ(blocks(sessions[i]).size(), 10u);
  }
}

TEST_F(RecordingWriterTest, PiecesAfterFinishAndFlushStartNewBlocks) {
  const auto a = new_session();
  const auto b = new_session();
  RecorderConfig config;
  config.batch_interval_ms = 60'000;
  RecordingWriter writer(path_, config);
  std::vector<Sample> samples;
  for (int k = 0; k < 90; ++k) samples.push_back(make_sample(k));
  ASSERT_TRUE(writer.submit_samples(a, std::span(samples).first(30)));
  ASSERT_TRUE(writer.submit_samples(b, std::span(samples).first(30)));
  writer.finish_session(a);  // a's block ends here, though later pieces arrive in this batch
  ASSERT_TRUE(writer.submit_samples(a, std::span(samples).subspan(30, 30)));
  ASSERT_TRUE(writer.submit_samples(b, std::span(samples).subspan(30, 30)));
  ASSERT_TRUE(writer.flush().ok());
  ASSERT_TRUE(writer.submit_samples(b, std::span(samples).subspan(60)));
  ASSERT_TRUE(writer.flush().ok());
  EXPECT_EQ(blocks(a), (std::vector<std::pair<std::int64_t, std::int64_t>>{{0, 30}, {1, 30}}));
  EXPECT_EQ(blocks(b), (std::vector<std::pair<std::int64_t, std::int64_t>>{{0, 60}, {1, 30}}));
  expect_samples(read_samples(a), 0, 60);
  expect_samples(read_samples(b), 0, 90);
}

TEST_F(RecordingWriterTest, WritesTheCurrentLayoutAfterVersion1Blocks) {
  // A database from before layout version 2: the writer appends version-2 blocks after the
  // old ones and the session reads back whole.
  const auto session = new_session();
  std::vector<Sample> samples;
  for (int k = 0; k < 400; ++k) samples.push_back(make_sample(k));
  auto insert = store_->database().connection().prepare(
      "INSERT INTO telemetry (session_id, seq, t0_s, sample_count, data) "
      "VALUES (?1, ?2, ?3, ?4, ?5)");
  ASSERT_TRUE(insert.ok());
  for (int b = 0; b < 2; ++b) {
    const auto block = std::span(samples).subspan(static_cast<std::size_t>(b) * 100, 100);
    const auto blob = pack_samples(block, TelemetryLayout::v1);
    insert->reset();
    insert->bind_int64(1, session);
    insert->bind_int64(2, b);
    insert->bind_double(3, block.front().t_s);
    insert->bind_int64(4, 100);
    insert->bind_blob(5, blob);
    ASSERT_TRUE(insert->run().ok());
  }
  {
    RecordingWriter writer(path_);
    ASSERT_TRUE(writer.submit_samples(session, std::span(samples).subspan(200)));
  }
  std::vector<int> versions;
  auto stmt = store_->database().connection().prepare(
      "SELECT data FROM telemetry WHERE session_id = ?1 ORDER BY seq");
  stmt->bind_int64(1, session);
  while (*stmt->step()) versions.push_back(stmt->column_blob(0)[2]);
  EXPECT_EQ(versions, (std::vector<int>{1, 1, kTelemetryLayoutVersion, kTelemetryLayoutVersion}));
  expect_samples(read_samples(session), 0, 400);
}

TEST_F(RecordingWriterTest, ReadersSeeAConsistentPrefixWhileRecording) {
  const auto session = new_session();
  RecorderConfig config;
  config.batch_interval_ms = 10;
  RecordingWriter writer(path_, config);
  std::atomic<bool> done{false};
  std::thread pump([&] {
    for (int k = 0; k < 4000; k += 20) {
      std::vector<Sample> burst;
      for (int j = 0; j < 20; ++j) burst.push_back(make_sample(k + j));
      EXPECT_TRUE(writer.submit_samples(session, burst));
      std::this_thread::sleep_for(std::chrono::microseconds(500));
    }
    EXPECT_TRUE(writer.flush().ok());
    done = true;
  });
  auto reader = Store::open(path_);
  ASSERT_TRUE(reader.ok());
  int reads = 0;
  std::size_t last = 0;
  while (!done.load()) {
    std::int64_t k = 0;
    bool prefix = true;
    auto status = reader->for_each_sample(session, [&](const Sample& s) {
      prefix = prefix && same_sample(s, make_sample(k));
      ++k;
    });
    ASSERT_TRUE(status.ok()) << status.error().message;
    EXPECT_TRUE(prefix);
    EXPECT_GE(static_cast<std::size_t>(k), last);
    last = static_cast<std::size_t>(k);
    ++reads;
  }
  pump.join();
  expect_samples(read_samples(session), 0, 4000);
  EXPECT_GT(reads, 0);
}

TEST_F(RecordingWriterTest, CrashKeepsCommittedData) {
  const auto session = new_session();
  store_.reset();  // the child must not share this process's connection
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    // The child records, commits part of it, then dies without any cleanup.
    RecorderConfig config;
    config.batch_interval_ms = 20;
    auto* writer = new RecordingWriter(path_, config);  // never destroyed
    writer->submit_event(session, state_event(0.0, SessionState::running));
    std::vector<Sample> samples;
    for (int k = 0; k < 8000; ++k) samples.push_back(make_sample(k));
    bool ok = writer->submit_samples(session, std::span(samples).first(5000));
    ok = ok && writer->flush().ok();
    ok = ok && writer->submit_samples(session, std::span(samples).subspan(5000));
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    _exit(ok ? 0 : 1);
  }
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status));
  ASSERT_EQ(WEXITSTATUS(status), 0);

  auto reopened = Store::open(path_);
  ASSERT_TRUE(reopened.ok()) << reopened.error().message;
  store_.emplace(std::move(reopened.value()));
  auto integrity = store_->database().connection().prepare("PRAGMA integrity_check");
  ASSERT_TRUE(*integrity->step());
  EXPECT_EQ(integrity->column_text(0), "ok");

  const auto got = read_samples(session);
  EXPECT_GE(got.size(), 5000u);  // everything flushed survived
  EXPECT_LE(got.size(), 8000u);
  expect_samples(got, 0, static_cast<std::int64_t>(got.size()));  // a prefix, nothing torn

  EXPECT_EQ(store_->get_session(session)->state, SessionState::running);
  auto marked = store_->mark_running_sessions_interrupted();
  ASSERT_TRUE(marked.ok());
  EXPECT_EQ(*marked, 1);
  auto s = store_->get_session(session);
  EXPECT_EQ(s->state, SessionState::interrupted);
  EXPECT_DOUBLE_EQ(*s->end_t_s, got.back().t_s);
}

TEST_F(RecordingWriterTest, OpenFailureIsAValue) {
  const auto bad = dir_.file("not_a_db.txt");
  testing::write_file(bad, "hello, not a database at all\n");
  auto opened = RecordingWriter::open(bad);
  ASSERT_FALSE(opened.ok());
  EXPECT_EQ(opened.error().code, "db_not_a_database");

  RecordingWriter writer(bad);
  EXPECT_FALSE(writer.open_status().ok());
  const std::vector<Sample> one = {make_sample(0)};
  EXPECT_FALSE(writer.submit_samples(1, one));
  EXPECT_EQ(writer.overflow_count(), 1u);
  writer.submit_event(1, state_event(0, SessionState::running));
  EXPECT_FALSE(writer.flush().ok());
}

TEST_F(RecordingWriterTest, Throughput) {
  const auto session = new_session();
  constexpr int kSamples = 500'000;
  std::vector<Sample> samples;
  samples.reserve(kSamples);
  for (int k = 0; k < kSamples; ++k) samples.push_back(make_sample(k));
  auto writer = RecordingWriter::open(path_);
  ASSERT_TRUE(writer.ok());
  const auto start = std::chrono::steady_clock::now();
  // A pump that keeps at most ~100k samples waiting, as a real one would (its own ring is
  // bounded), so this measures the sustained commit rate rather than first-touch page faults.
  for (int k = 0; k < kSamples; k += 1000) {
    while ((*writer)->queued_samples() > 100'000) {
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
    ASSERT_TRUE((*writer)->submit_samples(session, std::span(samples).subspan(k, 1000)));
  }
  const auto submitted = std::chrono::steady_clock::now();
  ASSERT_TRUE((*writer)->flush().ok());
  const auto end = std::chrono::steady_clock::now();
  const double seconds = std::chrono::duration<double>(end - start).count();
  const double submit_s = std::chrono::duration<double>(submitted - start).count();
  const auto stats = (*writer)->stats();
  std::cout << "[ throughput ] " << kSamples << " samples committed in " << seconds
            << " s = " << static_cast<double>(kSamples) / seconds / 1e6 << " M samples/s ("
            << stats.committed_batches << " batches, " << stats.committed_blocks
            << " blocks; submitting took " << submit_s * 1e3 << " ms)\n";
  RecordProperty("samples_per_s", std::to_string(static_cast<double>(kSamples) / seconds));
  EXPECT_EQ(*store_->count_samples(session), kSamples);
}

}  // namespace
}  // namespace bead::db
