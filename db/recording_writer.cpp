#include "db/recording_writer.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <thread>
#include <unordered_map>
#include <variant>
#include <vector>

#include "db/clock.hpp"
#include "db/statement.hpp"
#include "db/telemetry_codec.hpp"
#include "db/transaction.hpp"
#include "db/trial_columns.hpp"
#include "engine/core/thread_name.hpp"

namespace bead::db {

using engine::Error;
using engine::Result;
using engine::Sample;
using engine::SessionEvent;
using engine::SessionEventKind;
using engine::Status;

namespace {

struct FlushWaiter {
  bool done = false;  // guarded by Impl::mutex
  std::optional<Error> error;
};

struct SamplesItem {
  std::int64_t session_id;
  std::vector<Sample> samples;
};
struct TrialItem {
  TrialRow row;
};
struct EventItem {
  std::int64_t session_id;
  SessionEvent event;
  std::string created_at;
};
struct FinishItem {
  std::int64_t session_id;
};
struct FlushItem {
  std::shared_ptr<FlushWaiter> waiter;
};
using Item = std::variant<SamplesItem, TrialItem, EventItem, FinishItem, FlushItem>;

// A run of samples of one session refused by submit_samples, not yet recorded as an event.
struct DropRun {
  double first_t_s = 0.0;
  std::uint64_t count = 0;
};

// Writer-thread state of one session.
struct SessionBuffer {
  std::vector<Sample> partial;      // the block being filled
  std::uint64_t partial_batch = 0;  // the batch in which `partial` got its first sample
  std::int64_t next_seq = -1;       // -1: not yet read from the database
};

// Samples wait in buffers of this many (about 270 KB), one open buffer per session at a time;
// emptied buffers are reused, so a running recorder copies samples into memory it has touched
// before instead of fresh pages (in this VM a page fault costs more than copying the page).
// The pool holds up to 128 of them (~36 MB, ~260k samples: a batch at 1-2 M samples/s).
constexpr std::size_t kSamplesPerBuffer = 2048;
constexpr std::size_t kMaxPooledBuffers = 128;

bool is_rejection(const Error& error) {
  return error.code == engine::ErrorCode::db_constraint ||
         error.code == engine::ErrorCode::db_foreign_key;
}

}  // namespace

struct RecordingWriter::Impl {
  RecorderConfig config;
  std::optional<Database> database;
  std::optional<Error> open_error;

  // ---- shared with the submitting threads (guarded by mutex) ----
  mutable std::mutex mutex;
  std::condition_variable wake_cv;  // writer: flush requested, a backlog, or stopping
  std::condition_variable done_cv;  // flush waiters
  std::deque<Item> queue;
  std::unordered_map<std::int64_t, DropRun> drops;
  bool stop = false;
  bool flush_requested = false;
  std::size_t queue_samples = 0;  // samples in `queue`
  // A batch starts before its interval is up once this many samples wait in `queue` (set by
  // the constructor: max_queued_samples / 64, at least a block).
  std::size_t backlog_samples = 0;
  RecorderStats stats;  // overflow_samples mirrored from `overflow`
  std::optional<Error> last_error;
  std::vector<std::vector<Sample>> free_buffers;
  // The SamplesItem in `queue` that each session's next samples are appended to (so that the
  // sessions' submissions, interleaved by the pump, fill whole buffers). Cleared with `queue`;
  // a session's entry is dropped by finish_session and all of them by flush.
  std::unordered_map<std::int64_t, SamplesItem*> open_items;

  std::atomic<std::size_t> queued{0};
  std::atomic<std::uint64_t> overflow{0};
  // steady_clock nanoseconds at which `pending` was taken while it held nothing; 0: nothing
  // pending.
  std::atomic<std::int64_t> pending_since_ns{0};

  // ---- writer thread only ----
  std::deque<Item> pending;  // taken from `queue`, not yet committed
  std::unordered_map<std::int64_t, SessionBuffer> sessions;
  std::uint64_t batch_no = 0;
  std::optional<Error> carried_rejection;  // rejections since the last reported flush
  std::vector<std::uint8_t> blob;
  Statement insert_block, insert_trial, insert_event, update_state, next_seq_query;
  std::thread thread;

  // Per-batch bookkeeping, reset by write_batch.
  struct Batch {
    std::uint64_t samples_done = 0;  // written or rejected: no longer queued
    std::uint64_t samples = 0, blocks = 0, trials = 0, events = 0, rejected = 0,
                  rejected_samples = 0;
    std::optional<Error> rejection;  // since the last flush item of this batch
    std::vector<std::pair<std::shared_ptr<FlushWaiter>, std::optional<Error>>> flushes;
    std::vector<std::int64_t> finished;
  } batch;

  Status prepare_statements() {
    Connection& db = database->connection();
    struct {
      Statement* target;
      std::string_view sql;
    } const statements[] = {
        {&insert_block,
         "INSERT INTO telemetry (session_id, seq, t0_s, sample_count, data) "
         "VALUES (?1, ?2, ?3, ?4, ?5)"},
        {&insert_trial, trial_insert_sql()},
        {&insert_event,
         "INSERT INTO events (session_id, t_s, kind, state, value, created_at, by_user_id) "
         "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7)"},
        {&update_state,
         "UPDATE sessions SET state = ?2, "
         "started_at = CASE WHEN ?3 AND started_at IS NULL THEN ?5 ELSE started_at END, "
         "ended_at = CASE WHEN ?4 THEN ?5 ELSE ended_at END, "
         "end_t_s = CASE WHEN ?4 THEN ?6 ELSE end_t_s END WHERE id = ?1"},
        {&next_seq_query, "SELECT coalesce(max(seq) + 1, 0) FROM telemetry WHERE session_id = ?1"},
    };
    for (const auto& s : statements) {
      auto stmt = db.prepare(s.sql, /*persistent=*/true);
      if (!stmt) return stmt.error();
      *s.target = std::move(stmt.value());
    }
    return engine::Ok{};
  }

  // ---- submitting side (mutex held) ----

  void emit_drop_event_locked(std::int64_t session_id) {
    auto it = drops.find(session_id);
    if (it == drops.end()) return;
    SessionEvent event;
    event.t_s = it->second.first_t_s;
    event.kind = SessionEventKind::telemetry_overflow;
    event.value = static_cast<double>(it->second.count);
    queue.push_back(EventItem{session_id, event, utc_now_iso8601()});
    drops.erase(it);
  }

  // ---- writer side ----

  // A rejection (a constraint refused one item) is noted and tolerated: the batch goes on
  // without the item. Any other error is returned and aborts the batch.
  Status tolerate(Status status) {
    if (status || !is_rejection(status.error())) return status;
    ++batch.rejected;
    if (!batch.rejection) batch.rejection = status.error();
    std::lock_guard lock(mutex);
    last_error = status.error();
    return engine::Ok{};
  }

  Status write_block(std::int64_t session_id, SessionBuffer& buffer,
                     std::span<const Sample> samples) {
    if (buffer.next_seq < 0) {
      next_seq_query.reset();
      next_seq_query.bind_int64(1, session_id);
      auto row = next_seq_query.step();
      if (!row) return row.error();
      buffer.next_seq = *row ? next_seq_query.column_int64(0) : 0;
      next_seq_query.reset();
    }
    pack_samples(samples, blob);
    insert_block.reset();
    insert_block.bind_int64(1, session_id);
    insert_block.bind_int64(2, buffer.next_seq);
    insert_block.bind_double(3, samples.front().t_s);
    insert_block.bind_int64(4, static_cast<std::int64_t>(samples.size()));
    insert_block.bind_blob(5, blob);
    auto status = insert_block.run();
    insert_block.reset();
    if (!status) {
      if (is_rejection(status.error())) {
        batch.samples_done += samples.size();
        batch.rejected_samples += samples.size();
        Error error = status.error();
        error.message = "telemetry of session " + std::to_string(session_id) + ": " + error.message;
        return error;
      }
      return status;
    }
    ++buffer.next_seq;
    batch.samples_done += samples.size();
    batch.samples += samples.size();
    ++batch.blocks;
    return engine::Ok{};
  }

  // Writes the partial block of a session, if any.
  Status write_partial(std::int64_t session_id, SessionBuffer& buffer) {
    if (buffer.partial.empty()) return engine::Ok{};
    auto status = write_block(session_id, buffer, buffer.partial);
    buffer.partial.clear();
    return status;
  }

  Status apply(SamplesItem& item) {
    SessionBuffer& buffer = sessions[item.session_id];
    const std::size_t chunk = config.samples_per_chunk;
    std::span<const Sample> rest(item.samples);
    while (!rest.empty()) {
      if (buffer.partial.empty() && rest.size() >= chunk) {
        // A whole block straight from the submission, without copying it into `partial`.
        if (auto status = tolerate(write_block(item.session_id, buffer, rest.first(chunk)));
            !status) {
          return status;
        }
        rest = rest.subspan(chunk);
        continue;
      }
      if (buffer.partial.empty()) buffer.partial_batch = batch_no;
      const std::size_t take = std::min(chunk - buffer.partial.size(), rest.size());
      buffer.partial.insert(buffer.partial.end(), rest.begin(),
                            rest.begin() + static_cast<std::ptrdiff_t>(take));
      rest = rest.subspan(take);
      if (buffer.partial.size() >= chunk) {
        if (auto status = tolerate(write_partial(item.session_id, buffer)); !status) return status;
      }
    }
    return engine::Ok{};
  }

  Status apply(TrialItem& item) {
    const engine::TrialRecord& t = item.row.trial;
    Statement& s = insert_trial;
    s.reset();
    bind_trial(s, item.row);
    auto status = s.run();
    s.reset();
    if (status) {
      ++batch.trials;
      return status;
    }
    Error error = status.error();
    error.message = "trial " + std::to_string(t.index) + " of session " +
                    std::to_string(item.row.session_id) + ": " + error.message;
    return tolerate(error);
  }

  Status apply(EventItem& item) {
    const SessionEvent& e = item.event;
    const bool state_change = e.kind == SessionEventKind::state_changed;
    Statement& s = insert_event;
    s.reset();
    s.bind_int64(1, item.session_id);
    s.bind_double(2, e.t_s);
    s.bind_text(3, engine::to_string(e.kind));
    if (state_change) {
      s.bind_text(4, engine::to_string(e.state));
    } else {
      s.bind_null(4);
    }
    s.bind_double(5, e.value);
    s.bind_text(6, item.created_at);
    if (e.by_user > 0) {
      s.bind_int64(7, e.by_user);
    } else {
      s.bind_null(7);
    }
    auto status = s.run();
    s.reset();
    if (status && state_change) {
      Statement& u = update_state;
      u.reset();
      u.bind_int64(1, item.session_id);
      u.bind_text(2, engine::to_string(e.state));
      u.bind_bool(3, e.state == engine::SessionState::running);
      u.bind_bool(4, engine::is_terminal(e.state));
      u.bind_text(5, item.created_at);
      u.bind_double(6, e.t_s);
      status = u.run();
      u.reset();
    }
    if (status) {
      ++batch.events;
      return status;
    }
    Error error = status.error();
    error.message = "event of session " + std::to_string(item.session_id) + ": " + error.message;
    return tolerate(error);
  }

  Status apply(FinishItem& item) {
    auto it = sessions.find(item.session_id);
    if (it == sessions.end()) return engine::Ok{};
    if (auto status = tolerate(write_partial(item.session_id, it->second)); !status) {
      return status;
    }
    batch.finished.push_back(item.session_id);
    return engine::Ok{};
  }

  Status apply(FlushItem& item) {
    for (auto& [id, buffer] : sessions) {
      if (auto status = tolerate(write_partial(id, buffer)); !status) return status;
    }
    batch.flushes.emplace_back(item.waiter, batch.rejection);
    batch.rejection.reset();
    return engine::Ok{};
  }

  bool has_partials() const {
    for (const auto& [id, buffer] : sessions) {
      if (!buffer.partial.empty()) return true;
    }
    return false;
  }

  // Fails the flush waiters in `pending` that have not been answered yet.
  void fail_waiters(const Error& error) {
    std::lock_guard lock(mutex);
    for (auto& item : pending) {
      if (auto* flush = std::get_if<FlushItem>(&item); flush && !flush->waiter->done) {
        flush->waiter->done = true;
        flush->waiter->error = error;
      }
    }
    done_cv.notify_all();
  }

  // One transaction with everything in `pending` (and the aged partial blocks, or every
  // partial block when `final`). True when it committed.
  bool write_batch(bool final) {
    ++batch_no;
    batch = Batch{};
    batch.rejection = carried_rejection;
    const auto snapshot = sessions;  // restored when the batch fails

    Connection& db = database->connection();
    std::optional<Error> failure;
    auto tx = Transaction::begin(db);
    if (!tx) failure = tx.error();
    for (std::size_t i = 0; !failure && i < pending.size(); ++i) {
      Status status = std::visit([this](auto& item) { return apply(item); }, pending[i]);
      if (!status) failure = status.error();
    }
    // Partial blocks started in an earlier batch (or all of them when stopping).
    for (auto it = sessions.begin(); !failure && it != sessions.end(); ++it) {
      if (!final && it->second.partial_batch >= batch_no) continue;
      if (auto status = tolerate(write_partial(it->first, it->second)); !status) {
        failure = status.error();
      }
    }
    if (!failure) {
      auto committed = tx->commit();
      if (!committed) failure = committed.error();
    }
    if (failure) {
      // Roll back and keep `pending` (and the blocks as they were) for the next attempt.
      if (tx) tx->rollback();
      sessions = snapshot;
      failure->message = "writing a batch (will retry): " + failure->message;
      {
        std::lock_guard lock(mutex);
        ++stats.failed_batches;
        last_error = failure;
      }
      fail_waiters(*failure);
      return false;
    }

    for (std::int64_t id : batch.finished) sessions.erase(id);
    carried_rejection = batch.rejection;
    std::vector<std::vector<Sample>> emptied;
    for (auto& item : pending) {
      if (auto* samples = std::get_if<SamplesItem>(&item);
          samples != nullptr && samples->samples.capacity() == kSamplesPerBuffer) {
        samples->samples.clear();
        emptied.push_back(std::move(samples->samples));
      }
    }
    pending.clear();
    pending_since_ns.store(0);
    queued.fetch_sub(batch.samples_done);
    {
      std::lock_guard lock(mutex);
      ++stats.committed_batches;
      stats.committed_samples += batch.samples;
      stats.committed_blocks += batch.blocks;
      stats.committed_trials += batch.trials;
      stats.committed_events += batch.events;
      stats.rejected_items += batch.rejected;
      stats.rejected_samples += batch.rejected_samples;
      for (auto& buffer : emptied) {
        if (free_buffers.size() >= kMaxPooledBuffers) break;
        free_buffers.push_back(std::move(buffer));
      }
      for (auto& [waiter, rejection] : batch.flushes) {
        if (waiter->done) continue;  // already answered by a failed attempt
        waiter->done = true;
        waiter->error = rejection;
      }
    }
    done_cv.notify_all();
    return true;
  }

  void run() {
    using Clock = std::chrono::steady_clock;
    const auto interval = std::chrono::milliseconds(config.batch_interval_ms);
    auto next = Clock::now() + interval;
    int final_attempts = 0;
    for (;;) {
      bool stopping = false;
      {
        std::unique_lock lock(mutex);
        // A backlog does not shorten the wait after a failed batch (pending still holds it):
        // that one is retried at the next interval.
        wake_cv.wait_until(lock, next, [this] {
          return stop || flush_requested || (pending.empty() && queue_samples >= backlog_samples);
        });
        queue_samples = 0;
        if (pending.empty()) {
          pending.swap(queue);
        } else {
          for (auto& item : queue) pending.push_back(std::move(item));
          queue.clear();
        }
        open_items.clear();
        flush_requested = false;
        stopping = stop;
      }
      next = Clock::now() + interval;
      if (!pending.empty() && pending_since_ns.load() == 0)
        pending_since_ns.store(
            std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch())
                .count());
      const bool work = !pending.empty() || has_partials();
      if (work && !write_batch(stopping) && stopping) {
        if (++final_attempts < std::max(1, config.shutdown_attempts)) {
          std::this_thread::sleep_for(interval);
          continue;
        }
        // Give up: what is still pending is lost; answer anyone still waiting.
        fail_waiters(Error{engine::ErrorCode::db_error,
                           "the recording writer stopped before committing", ""});
        return;
      }
      if (stopping) {
        std::lock_guard lock(mutex);
        if (queue.empty()) return;
      }
    }
  }
};

RecordingWriter::RecordingWriter(const std::string& path, const RecorderConfig& config)
    : impl_(std::make_unique<Impl>()) {
  Impl& d = *impl_;
  d.config = config;
  d.config.samples_per_chunk = std::max<std::size_t>(1, config.samples_per_chunk);
  d.config.batch_interval_ms = std::max(1, config.batch_interval_ms);
  d.backlog_samples = std::max(d.config.samples_per_chunk, config.max_queued_samples / 64);
  auto database = Database::open(path, config.open_options);
  if (!database) {
    d.open_error = database.error();
    return;
  }
  d.database.emplace(std::move(database.value()));
  if (auto status = d.prepare_statements(); !status) {
    d.open_error = status.error();
    return;
  }
  d.thread = std::thread([&d] {
    engine::name_this_thread("bead-writer");
    d.run();
  });
}

RecordingWriter::~RecordingWriter() {
  Impl& d = *impl_;
  if (!d.thread.joinable()) return;
  {
    std::lock_guard lock(d.mutex);
    for (auto& [id, run] : d.drops) {
      SessionEvent event;
      event.t_s = run.first_t_s;
      event.kind = SessionEventKind::telemetry_overflow;
      event.value = static_cast<double>(run.count);
      d.queue.push_back(EventItem{id, event, utc_now_iso8601()});
    }
    d.drops.clear();
    d.stop = true;
  }
  d.wake_cv.notify_all();
  d.thread.join();
}

Result<std::unique_ptr<RecordingWriter>> RecordingWriter::open(const std::string& path,
                                                               const RecorderConfig& config) {
  auto writer = std::make_unique<RecordingWriter>(path, config);
  if (auto status = writer->open_status(); !status) return status.error();
  return writer;
}

Status RecordingWriter::open_status() const {
  if (impl_->open_error) return *impl_->open_error;
  return engine::Ok{};
}

bool RecordingWriter::submit_samples(std::int64_t session_id, std::span<const Sample> samples) {
  Impl& d = *impl_;
  if (samples.empty()) return true;
  if (d.open_error) {
    d.overflow.fetch_add(samples.size());
    return false;
  }
  std::lock_guard lock(d.mutex);
  if (d.queued.load() + samples.size() > d.config.max_queued_samples) {
    d.overflow.fetch_add(samples.size());
    DropRun& run = d.drops[session_id];
    if (run.count == 0) run.first_t_s = samples.front().t_s;
    run.count += samples.size();
    return false;
  }
  d.emit_drop_event_locked(session_id);
  d.queued.fetch_add(samples.size());
  const bool below_backlog = d.queue_samples < d.backlog_samples;
  d.queue_samples += samples.size();
  if (below_backlog && d.queue_samples >= d.backlog_samples) d.wake_cv.notify_one();
  SamplesItem*& open = d.open_items[session_id];
  while (!samples.empty()) {
    if (open == nullptr || open->samples.size() >= kSamplesPerBuffer) {
      std::vector<Sample> buffer;
      if (!d.free_buffers.empty()) {
        buffer = std::move(d.free_buffers.back());
        d.free_buffers.pop_back();
      } else {
        buffer.reserve(kSamplesPerBuffer);
      }
      d.queue.push_back(SamplesItem{session_id, std::move(buffer)});
      open = &std::get<SamplesItem>(d.queue.back());  // deque: stays valid while it grows
    }
    const std::size_t take = std::min(samples.size(), kSamplesPerBuffer - open->samples.size());
    open->samples.insert(open->samples.end(), samples.begin(),
                         samples.begin() + static_cast<std::ptrdiff_t>(take));
    samples = samples.subspan(take);
  }
  return true;
}

void RecordingWriter::submit_trial(std::int64_t session_id, const engine::TrialRecord& trial,
                                   std::string metrics_json, int analysis_version) {
  Impl& d = *impl_;
  if (d.open_error) return;
  std::lock_guard lock(d.mutex);
  d.queue.push_back(
      TrialItem{TrialRow{session_id, trial, std::move(metrics_json), analysis_version}});
}

void RecordingWriter::submit_event(std::int64_t session_id, const SessionEvent& event) {
  Impl& d = *impl_;
  if (d.open_error) return;
  std::string created_at = utc_now_iso8601();
  std::lock_guard lock(d.mutex);
  d.queue.push_back(EventItem{session_id, event, std::move(created_at)});
}

void RecordingWriter::finish_session(std::int64_t session_id) {
  Impl& d = *impl_;
  if (d.open_error) return;
  std::lock_guard lock(d.mutex);
  d.emit_drop_event_locked(session_id);
  d.open_items.erase(session_id);
  d.queue.push_back(FinishItem{session_id});
}

Status RecordingWriter::flush() {
  Impl& d = *impl_;
  if (d.open_error) return *d.open_error;
  auto waiter = std::make_shared<FlushWaiter>();
  std::unique_lock lock(d.mutex);
  std::vector<std::int64_t> dropped;
  for (const auto& [id, run] : d.drops) dropped.push_back(id);
  for (std::int64_t id : dropped) d.emit_drop_event_locked(id);
  d.open_items.clear();
  d.queue.push_back(FlushItem{waiter});
  d.flush_requested = true;
  d.wake_cv.notify_one();
  d.done_cv.wait(lock, [&] { return waiter->done; });
  if (waiter->error) return *waiter->error;
  return engine::Ok{};
}

std::uint64_t RecordingWriter::overflow_count() const {
  return impl_->overflow.load();
}

std::size_t RecordingWriter::queued_samples() const {
  return impl_->queued.load();
}

RecorderStats RecordingWriter::stats() const {
  std::lock_guard lock(impl_->mutex);
  RecorderStats stats = impl_->stats;
  stats.overflow_samples = impl_->overflow.load();
  return stats;
}

std::optional<Error> RecordingWriter::last_error() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->last_error;
}

}  // namespace bead::db

namespace bead::db {

std::optional<std::chrono::steady_clock::duration> RecordingWriter::uncommitted_for() const {
  const std::int64_t since = impl_->pending_since_ns.load();
  if (since == 0) return std::nullopt;
  const auto now = std::chrono::steady_clock::now().time_since_epoch();
  return std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      now - std::chrono::nanoseconds(since));
}

}  // namespace bead::db
