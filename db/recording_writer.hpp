#pragma once

// The single database writer of recorded sessions (docs/architecture.md "Threads and data
// flow"): one thread with its own connection (WAL, synchronous=NORMAL, prepared statements)
// that commits whatever was submitted in one transaction per batch (every batch_interval_ms, or
// sooner once max_queued_samples / 64 samples wait, so that a burst does not sit out the
// interval).
//
// The submit_* calls come from the telemetry pump (never from the control tick). They take a
// mutex only to append to an in-memory queue and never wait on the disk: the writer thread
// swaps the queue out under that mutex and does all SQLite work (encoding included) without
// holding it. A session's samples go into that session's open buffer of 2048 samples, so a pump
// that submits a few samples of each session in turn fills whole buffers (reused once committed).
//
// Telemetry: a session's samples are grouped into blocks of samples_per_chunk samples, one
// telemetry row per block with seq increasing from 0 (or from the session's last stored seq + 1),
// packed by db/telemetry_codec.hpp (layout version 2, about 85 bytes per sample). Throughput:
// tests/bench/ingest_bench and docs/benchmarks.md "Telemetry ingest".
// A partial block is written by flush(), by finish_session(), and by the batch after the one in
// which it was started if it has not filled by then, so no sample waits in memory for more than
// about two batch intervals (e.g. while a session is paused).
//
// Bounded memory: at most max_queued_samples samples wait (submitted, not yet committed). When a
// submission does not fit, submit_samples returns false, the samples are dropped and counted in
// overflow_count(), and the writer records one telemetry_overflow event per run of dropped
// samples of a session (t_s = the first dropped sample, value = how many were dropped) once
// that session's samples are accepted again, or at flush()/finish_session(). Callers need not
// record these drops themselves.
//
// Failures: a batch that fails (disk full, I/O error, the database locked for longer than the
// busy timeout) is rolled back and retried whole at the next interval; nothing submitted is
// dropped because of it (the queue bound still applies). An item that a constraint refuses
// (an unknown session id, a trial index stored twice) is left out, counted in
// RecorderStats::rejected_items, and reported by the next flush(); it is not retried.
//
// Durability: committed data is never rolled back by the writer. If the process dies, what is
// lost is what was not yet committed: at most the last batch interval's submissions plus each
// session's partial block (younger than one further interval). synchronous=NORMAL keeps every
// commit through a process crash; after an OS crash or power loss WAL may also lose the last
// commits before a checkpoint (the database stays consistent).

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>

#include "db/database.hpp"
#include "engine/core/result.hpp"
#include "engine/therapy/sample.hpp"

namespace bead::db {

struct RecorderConfig {
  std::size_t max_queued_samples = 2'000'000;  // ~290 MB of engine::Sample at most
  int batch_interval_ms = 100;                 // batches this far apart (sooner on a backlog)
  std::size_t samples_per_chunk = 100;         // samples per telemetry row (100 ms at 1 kHz)
  int shutdown_attempts = 3;                   // final commit attempts in the destructor
  OpenOptions open_options;
};

struct RecorderStats {
  std::uint64_t committed_samples = 0;
  std::uint64_t committed_blocks = 0;  // telemetry rows
  std::uint64_t committed_trials = 0;
  std::uint64_t committed_events = 0;
  std::uint64_t committed_batches = 0;  // transactions
  std::uint64_t failed_batches = 0;     // rolled back and retried
  std::uint64_t rejected_items = 0;     // refused by a constraint, not retried
  std::uint64_t rejected_samples = 0;   // samples in rejected telemetry blocks
  std::uint64_t overflow_samples = 0;   // = overflow_count()
};

class RecordingWriter {
 public:
  // Opens the database (migrating it) and starts the writer thread; an error value when the
  // database cannot be opened.
  static engine::Result<std::unique_ptr<RecordingWriter>> open(const std::string& path,
                                                               const RecorderConfig& config = {});

  // As open(), for callers that want an object either way: when opening failed, open_status()
  // holds the error, no thread runs, submit_samples returns false (counted as overflow), the
  // other submit_* calls do nothing and flush() returns the error.
  explicit RecordingWriter(const std::string& path, const RecorderConfig& config = {});
  // Flushes everything submitted (partial blocks included) and joins the thread.
  ~RecordingWriter();

  RecordingWriter(const RecordingWriter&) = delete;
  RecordingWriter& operator=(const RecordingWriter&) = delete;

  engine::Status open_status() const;

  // Queues samples (copied) of a session, in time order. False when they do not fit in the
  // queue (see above). Thread-safe; never blocks on the disk.
  bool submit_samples(std::int64_t session_id, std::span<const engine::Sample> samples);
  // Queues a finished trial (trials row with metrics_json '{}' and analysis_version 0).
  // `metrics_json` (with `analysis_version`) is stored with it; "{}" and 0: not analysed.
  void submit_trial(std::int64_t session_id, const engine::TrialRecord& trial,
                    std::string metrics_json = "{}", int analysis_version = 0);
  // Queues an event (events row, created_at = now). A state_changed event also updates the
  // session row: state; started_at (= the event's created_at) when it enters running for the
  // first time; ended_at and end_t_s (= the event's t_s) when the new state is terminal.
  void submit_event(std::int64_t session_id, const engine::SessionEvent& event);
  // Writes the session's partial block and forgets its buffer (call after its last samples).
  void finish_session(std::int64_t session_id);

  // Blocks until everything submitted before the call is committed (partial blocks included).
  // Returns an error when the batch carrying it failed (the data stays queued and is retried)
  // or when items since the previous flush were rejected by a constraint.
  engine::Status flush();

  std::uint64_t overflow_count() const;  // samples refused by submit_samples
  std::size_t queued_samples() const;    // submitted and not yet committed
  RecorderStats stats() const;
  std::optional<engine::Error> last_error() const;  // the most recent batch or item failure
  // How long the oldest data the writer has taken and not yet committed has waited (its batch
  // blocked on a locked database, or failing: disk full); nullopt when nothing waits.
  // Thread-safe, never blocks.
  std::optional<std::chrono::steady_clock::duration> uncommitted_for() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace bead::db
