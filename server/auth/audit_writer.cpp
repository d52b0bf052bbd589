#include "server/auth/audit_writer.hpp"

#include <chrono>
#include <utility>
#include <vector>

#include "db/transaction.hpp"
#include "engine/core/thread_name.hpp"
#include "server/http/router.hpp"

namespace bead::server {

namespace {
constexpr std::size_t kBatch = 256;
constexpr auto kRetryDelay = std::chrono::milliseconds(200);
}  // namespace

AuditWriter::AuditWriter(db::AccountStore store, AuditWriterConfig config)
    : store_(std::move(store)), config_(config), thread_([this] {
        engine::name_this_thread("bead-audit");
        run();
      }) {}

AuditWriter::~AuditWriter() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  thread_.join();
}

void AuditWriter::append(db::AuditEntry entry) {
  {
    std::lock_guard lock(mutex_);
    ++appended_;
    if (queue_.size() >= config_.max_queued) {
      ++dropped_;
      ++stored_;
      written_.notify_all();
      return;
    }
    queue_.push_back(std::move(entry));
  }
  wake_.notify_one();
}

void AuditWriter::flush() {
  std::unique_lock lock(mutex_);
  const auto target = appended_;
  written_.wait(lock, [&] { return stored_ >= target || stopping_; });
}

std::uint64_t AuditWriter::dropped() const {
  std::lock_guard lock(mutex_);
  return dropped_;
}

void AuditWriter::run() {
  std::vector<db::AuditEntry> batch;
  for (;;) {
    {
      std::unique_lock lock(mutex_);
      wake_.wait(lock, [&] { return stopping_ || !queue_.empty(); });
      if (queue_.empty()) return;  // stopping, and everything is written
      while (!queue_.empty() && batch.size() < kBatch) {
        batch.push_back(std::move(queue_.front()));
        queue_.pop_front();
      }
    }
    engine::Status status = engine::Ok{};
    {
      auto tx = db::Transaction::begin(store_.database().connection());
      if (!tx) {
        status = tx.error();
      } else {
        for (const auto& entry : batch) {
          status = store_.append_audit(entry);
          if (!status) break;
        }
        if (status) status = tx->commit();
      }
    }
    if (!status) {
      log_error("audit log: cannot write " + std::to_string(batch.size()) +
                " entries (will retry): " + status.error().message);
      std::unique_lock lock(mutex_);
      for (auto it = batch.rbegin(); it != batch.rend(); ++it) queue_.push_front(std::move(*it));
      batch.clear();
      if (stopping_) {
        dropped_ += queue_.size();
        stored_ += queue_.size();
        queue_.clear();
        written_.notify_all();
        return;
      }
      wake_.wait_for(lock, kRetryDelay, [&] { return stopping_; });
      continue;
    }
    {
      std::lock_guard lock(mutex_);
      stored_ += batch.size();
    }
    batch.clear();
    written_.notify_all();
  }
}

}  // namespace bead::server
