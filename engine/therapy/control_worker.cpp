#include "engine/therapy/control_worker.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/prctl.h>

#include <algorithm>
#include <chrono>

namespace bead::engine {

ControlWorker::ControlWorker(ControlWorkerConfig config) : config_(config) {
  owned_.reserve(config_.max_sessions);
  inbox_.reserve(config_.max_sessions);
  adopting_.reserve(config_.max_sessions);
  thread_ = std::thread([this] { run(); });
}

ControlWorker::~ControlWorker() {
  {
    std::lock_guard lock(inbox_mutex_);
    stopping_.store(true);
  }
  inbox_ready_.notify_all();
  thread_.join();
}

void ControlWorker::add(std::shared_ptr<Session> session) {
  load_.fetch_add(1, std::memory_order_relaxed);
  {
    std::lock_guard lock(inbox_mutex_);
    inbox_.push_back(std::move(session));
  }
  inbox_ready_.notify_one();
}

bool ControlWorker::adopt() {
  {
    std::unique_lock lock(inbox_mutex_, std::try_to_lock);
    if (!lock.owns_lock() || inbox_.empty()) return false;
    adopting_.swap(inbox_);
  }
  // Building a device takes a while: done outside the lock so add() never waits on it.
  for (auto& session : adopting_) {
    session->attach();
    owned_.push_back(std::move(session));
  }
  adopting_.clear();
  return true;
}

void ControlWorker::make_realtime() {
  // Wake-ups as exact as the kernel allows, and a real-time priority when permitted (root or
  // CAP_SYS_NICE), so that other load on the machine does not delay the robot's ticks.
  prctl(PR_SET_TIMERSLACK, 1UL, 0UL, 0UL, 0UL);
  sched_param param{};
  param.sched_priority = config_.realtime_priority;
  realtime_priority_.store(config_.realtime_priority > 0 &&
                           pthread_setschedparam(pthread_self(), SCHED_FIFO, &param) == 0);
}

void ControlWorker::run() {
  using clock = std::chrono::steady_clock;
  if (config_.pacing == Pacing::realtime) make_realtime();
  const auto period = std::chrono::duration_cast<clock::duration>(
      std::chrono::duration<double>(1.0 / config_.rate_hz));
  auto deadline = clock::now();
  while (!stopping_.load(std::memory_order_relaxed)) {
    // Attaching new sessions took time that no tick was late for: start the deadlines afresh.
    if (adopt()) deadline = clock::now();
    if (owned_.empty()) {
      std::unique_lock lock(inbox_mutex_);
      inbox_ready_.wait_for(lock, std::chrono::milliseconds(50),
                            [this] { return stopping_.load() || !inbox_.empty(); });
      deadline = clock::now();
      continue;
    }
    for (const auto& session : owned_) {
      if (config_.pacing == Pacing::fast && !session->has_ring_room()) continue;
      session->tick();
    }
    periods_.fetch_add(1, std::memory_order_relaxed);

    // Finished sessions leave; the telemetry pump still holds them, so none is freed here.
    const auto before = owned_.size();
    std::erase_if(owned_, [](const std::shared_ptr<Session>& s) { return s->finished(); });
    load_.fetch_sub(before - owned_.size(), std::memory_order_relaxed);

    if (config_.pacing == Pacing::fast) {
      // Every session waiting for its consumer: let it catch up.
      if (std::none_of(owned_.begin(), owned_.end(),
                       [](const auto& session) { return session->has_ring_room(); }))
        std::this_thread::sleep_for(std::chrono::microseconds(200));
      continue;
    }
    deadline += period;
    const auto now = clock::now();
    if (now > deadline) {
      misses_.fetch_add(1, std::memory_order_relaxed);
      for (const auto& session : owned_) session->add_deadline_miss();
      // Far behind (the machine stalled): start afresh rather than burst to catch up.
      if (now - deadline > 20 * period) deadline = now;
      continue;
    }
    std::this_thread::sleep_until(deadline);
  }
}

}  // namespace bead::engine
