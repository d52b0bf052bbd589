// Appends audit entries (db::AccountStore::append_audit) on a thread of its own, so that a
// request never waits for the database's write lock, which the telemetry writer holds while it
// commits a batch. Entries are written in the order given, several to a transaction when they
// queue up. flush() waits until everything given so far is stored (GET /api/audit calls it, so
// a reader sees its own requests). A failed write is logged to stderr, the entry kept and
// retried; entries beyond `max_queued` (a database gone for long) are dropped and counted.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <thread>

#include "db/accounts.hpp"

namespace bead::server {

struct AuditWriterConfig {
  std::size_t max_queued = 100'000;
};

class AuditWriter {
 public:
  AuditWriter(db::AccountStore store, AuditWriterConfig config = {});
  ~AuditWriter();  // writes what is queued, then stops
  AuditWriter(const AuditWriter&) = delete;
  AuditWriter& operator=(const AuditWriter&) = delete;

  void append(db::AuditEntry entry);
  void flush();
  std::uint64_t dropped() const;

 private:
  void run();

  db::AccountStore store_;
  const AuditWriterConfig config_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::condition_variable written_;
  std::deque<db::AuditEntry> queue_;
  std::uint64_t appended_ = 0;  // entries given
  std::uint64_t stored_ = 0;    // entries stored or dropped
  std::uint64_t dropped_ = 0;
  bool stopping_ = false;
  std::thread thread_;
};

}  // namespace bead::server
