#include "server/http/work_pool.hpp"

#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>
#include <exception>

#include "engine/core/thread_name.hpp"
#include "server/http/router.hpp"

namespace bead::server {

WorkPool::WorkPool(WorkPoolConfig config) : config_(std::move(config)) {
  const int n = std::max(1, config_.threads);
  threads_.reserve(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    threads_.emplace_back([this, i] {
      engine::name_this_thread(config_.name + std::to_string(i));
      // Linux: a thread's own nice value, by its thread id. Best effort.
      if (config_.nice != 0)
        (void)setpriority(PRIO_PROCESS, static_cast<id_t>(syscall(SYS_gettid)), config_.nice);
      run();
    });
  }
}

WorkPool::~WorkPool() {
  shutdown();
}

bool WorkPool::try_post(std::function<void()> task) {
  {
    std::lock_guard lock(mutex_);
    if (stopping_ || queue_.size() >= config_.queue_limit) {
      ++refused_;
      return false;
    }
    queue_.push_back(std::move(task));
  }
  wake_.notify_one();
  return true;
}

void WorkPool::shutdown() {
  std::deque<std::function<void()>> dropped;
  {
    std::lock_guard lock(mutex_);
    if (stopping_ && threads_.empty()) return;
    stopping_ = true;
    dropped.swap(queue_);
  }
  wake_.notify_all();
  dropped.clear();  // outside the lock: a task's captures may post or lock elsewhere
  for (auto& t : threads_)
    if (t.joinable() && t.get_id() != std::this_thread::get_id()) t.join();
  std::lock_guard lock(mutex_);
  threads_.clear();
}

bool WorkPool::wait_idle(std::chrono::milliseconds timeout) {
  std::unique_lock lock(mutex_);
  return idle_.wait_for(lock, timeout, [this] { return running_ == 0 && queue_.empty(); });
}

WorkPool::Figures WorkPool::figures() const {
  std::lock_guard lock(mutex_);
  return Figures{static_cast<std::size_t>(std::max(1, config_.threads)), queue_.size(), running_,
                 refused_};
}

void WorkPool::run() {
  for (;;) {
    std::function<void()> task;
    {
      std::unique_lock lock(mutex_);
      wake_.wait(lock, [&] { return stopping_ || !queue_.empty(); });
      if (queue_.empty()) return;  // stopping
      task = std::move(queue_.front());
      queue_.pop_front();
      ++running_;
    }
    try {
      task();
    } catch (const std::exception& e) {
      log_error(std::string("a work pool task threw: ") + e.what());
    } catch (...) {
      log_error("a work pool task threw a non-exception");
    }
    task = nullptr;  // its captures go before the task counts as done
    std::lock_guard lock(mutex_);
    --running_;
    if (running_ == 0 && queue_.empty()) idle_.notify_all();
  }
}

}  // namespace bead::server
