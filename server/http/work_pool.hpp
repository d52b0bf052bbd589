// The threads that do a request's blocking work (the database, the disk, rendering reports and
// PDFs, exports, password checks), so that the io threads never wait for it and stay free for
// the E-STOP. Bounded: a task beyond `queue_limit` waiting ones is refused (the caller answers
// 503 busy with Retry-After). Tasks run in the order given, any number of them at once up to
// `threads`. Thread-safe.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace bead::server {

struct WorkPoolConfig {
  int threads = 4;                 // at least 1
  std::size_t queue_limit = 256;   // tasks waiting for a thread; more are refused
  std::string name = "bead-work";  // threads are named <name><i> (top -H, perf)
  // The threads' nice value: above 0, the io threads (which the E-STOP comes through) get the
  // CPU first when both want it; a report or a password check only takes longer.
  int nice = 10;
};

class WorkPool {
 public:
  explicit WorkPool(WorkPoolConfig config = {});
  ~WorkPool();  // shutdown()
  WorkPool(const WorkPool&) = delete;
  WorkPool& operator=(const WorkPool&) = delete;

  // Queues `task`; false (and the task is dropped) when the queue is full or the pool is shut
  // down. A task must not throw (an exception is logged and swallowed).
  bool try_post(std::function<void()> task);
  // Refuses new tasks, drops the waiting ones (unrun), waits for the running ones and joins.
  // Idempotent.
  void shutdown();
  // Waits until nothing waits or runs, at most `timeout`; true when idle.
  bool wait_idle(std::chrono::milliseconds timeout);

  struct Figures {
    std::size_t threads = 0;
    std::size_t queued = 0;     // waiting now
    std::size_t running = 0;    // running now
    std::uint64_t refused = 0;  // since the start
  };
  Figures figures() const;

 private:
  void run();

  const WorkPoolConfig config_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::condition_variable idle_;
  std::deque<std::function<void()>> queue_;
  std::size_t running_ = 0;
  std::uint64_t refused_ = 0;
  bool stopping_ = false;
  std::vector<std::thread> threads_;
};

}  // namespace bead::server
