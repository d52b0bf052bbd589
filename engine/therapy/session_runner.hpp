#pragma once

#include <memory>
#include <vector>

#include "engine/therapy/control_worker.hpp"

namespace bead::engine {

struct SessionRunnerConfig {
  unsigned realtime_workers = 0;  // 0: one per core but one
  double rate_hz = 1000.0;
};

// The pool of control workers: realtime sessions spread over the realtime workers by load;
// fast sessions share one worker that never sleeps.
class SessionRunner {
 public:
  explicit SessionRunner(SessionRunnerConfig config = {});
  void run(std::shared_ptr<Session> session);
  std::uint64_t deadline_misses() const;
  std::uint64_t periods() const;

 private:
  std::vector<std::unique_ptr<ControlWorker>> realtime_;
  std::unique_ptr<ControlWorker> fast_;
};

}  // namespace bead::engine
