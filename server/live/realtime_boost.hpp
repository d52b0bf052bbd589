// Runs the calling thread under SCHED_FIFO for as long as the object lives, then puts back the
// thread's own policy (issue 10). For the few steps of an e-stop on an io thread: without it,
// the telemetry pump (SCHED_FIFO 20) and the rest of the machine's work may hold the request up
// between its arrival and the command reaching the session. A thread that may not (no root or
// CAP_SYS_NICE), or that already runs at least this high, is left as it is.
#pragma once

#include <sched.h>

namespace bead::server {

class RealtimeBoost {
 public:
  explicit RealtimeBoost(int priority);
  ~RealtimeBoost();
  RealtimeBoost(const RealtimeBoost&) = delete;
  RealtimeBoost& operator=(const RealtimeBoost&) = delete;

  bool active() const { return active_; }

 private:
  bool active_ = false;
  int policy_ = SCHED_OTHER;
  sched_param param_{};
};

}  // namespace bead::server
