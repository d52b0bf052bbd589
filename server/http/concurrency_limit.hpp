// At most `max` of one kind of work at once (PDFs, HTML reports, exports): a Slot is taken before
// the work starts and given back when it ends, and work that finds none free is refused at once
// (503 busy with Retry-After) rather than queued behind the others. Thread-safe, lock-free.
#pragma once

#include <atomic>
#include <memory>

namespace bead::server {

class ConcurrencyLimit {
 public:
  explicit ConcurrencyLimit(int max) : max_(max) {}

  // Holds one place for its life, when one was free (taken()).
  class Slot {
   public:
    explicit Slot(std::shared_ptr<ConcurrencyLimit> limit) : limit_(std::move(limit)) {
      taken_ = limit_->used_.fetch_add(1) < limit_->max_;
      if (!taken_) limit_->used_.fetch_sub(1);
    }
    ~Slot() {
      if (taken_) limit_->used_.fetch_sub(1);
    }
    Slot(const Slot&) = delete;
    Slot& operator=(const Slot&) = delete;
    bool taken() const { return taken_; }

   private:
    std::shared_ptr<ConcurrencyLimit> limit_;
    bool taken_ = false;
  };

  int max() const { return max_; }
  int in_use() const { return used_.load(); }

 private:
  const int max_;
  std::atomic<int> used_{0};
};

}  // namespace bead::server
