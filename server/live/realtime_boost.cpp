#include "server/live/realtime_boost.hpp"

#include <pthread.h>

namespace bead::server {

RealtimeBoost::RealtimeBoost(int priority) {
  if (priority <= 0 || pthread_getschedparam(pthread_self(), &policy_, &param_) != 0) return;
  if ((policy_ == SCHED_FIFO || policy_ == SCHED_RR) && param_.sched_priority >= priority) return;
  sched_param boosted{};
  boosted.sched_priority = priority;
  active_ = pthread_setschedparam(pthread_self(), SCHED_FIFO, &boosted) == 0;
}

RealtimeBoost::~RealtimeBoost() {
  if (active_) (void)pthread_setschedparam(pthread_self(), policy_, &param_);
}

}  // namespace bead::server
