#pragma once

#include <mutex>
#include <utility>

#include "db/store.hpp"

namespace bead::server {

// The read/write connection that the work pool's threads share, one at a time. No io thread
// takes it: whatever may wait for the database runs on the pool.
class SharedStore {
 public:
  explicit SharedStore(db::Store store) : store_(std::move(store)) {}

  // f(db::Store&) under the lock; returns what f returns.
  template <class F>
  decltype(auto) with(F&& f) {
    std::lock_guard lock(mutex_);
    return std::forward<F>(f)(store_);
  }

 private:
  std::mutex mutex_;
  db::Store store_;
};

}  // namespace bead::server
