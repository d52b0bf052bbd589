// A gate that holds every thread waiting on it until it is opened, and counts them: for tests
// that keep a pool's threads busy on purpose.
#pragma once

#include <atomic>
#include <condition_variable>
#include <mutex>

namespace bead::test {

struct Gate {
  std::mutex mutex;
  std::condition_variable cv;
  bool open = false;
  std::atomic<int> waiting{0};

  void wait() {
    waiting.fetch_add(1);
    std::unique_lock lock(mutex);
    cv.wait(lock, [&] { return open; });
  }
  void release() {
    {
      std::lock_guard lock(mutex);
      open = true;
    }
    cv.notify_all();
  }
};

}  // namespace bead::test
