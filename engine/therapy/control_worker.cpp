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
  order_.reserve(config_.max_sessions);
  rest_.reserve(config_.max_sessions);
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

namespace {

std::int64_t ns(std::chrono::steady_clock::duration d) {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(d).count();
}

inline void cpu_relax() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#endif
}

}  // namespace

void tick_order(const std::vector<std::shared_ptr<Session>>& owned, std::vector<Session*>& order,
                std::vector<Session*>& rest) {
  // One look at each session: a stop that arrives meanwhile waits for the next period, and no
  // session is ticked twice or left out.
  order.clear();
  rest.clear();
  for (const auto& session : owned)
    (session->stop_pending() ? order : rest).push_back(session.get());
  order.insert(order.end(), rest.begin(), rest.end());
}

void ControlWorker::tick_one(Session& session, std::chrono::steady_clock::time_point due_start,
                             std::chrono::steady_clock::time_point deadline,
                             std::chrono::steady_clock::time_point& t) {
  const bool paced = config_.pacing == Pacing::realtime;
  if (!paced && !session.has_ring_room()) return;
  const auto start = t;
  session.tick();
  t = std::chrono::steady_clock::now();
  const std::int64_t duration = ns(t - start);
  if (paced) {
    const std::int64_t lateness = ns(start - due_start);
    const bool missed = t > deadline;
    session.timing().record(lateness, duration, missed);
    timing_.record(lateness, duration, missed);
  } else {
    session.timing().record_unpaced(duration);
    timing_.record_unpaced(duration);
  }
}

void ControlWorker::tick_owned(std::chrono::steady_clock::time_point due_start,
                               std::chrono::steady_clock::duration period) {
  const auto deadline = due_start + period;
  // One clock read per tick: a tick ends when the next one starts.
  auto t = std::chrono::steady_clock::now();
  if (config_.pacing == Pacing::realtime) wake_lateness_.record(ns(t - due_start));
  tick_order(owned_, order_, rest_);
  for (Session* session : order_) tick_one(*session, due_start, deadline, t);
}

void ControlWorker::wait_until(std::chrono::steady_clock::time_point when) const {
  using clock = std::chrono::steady_clock;
  if (config_.spin_us <= 0) {
    std::this_thread::sleep_until(when);
    return;
  }
  const auto wake = when - std::chrono::microseconds(config_.spin_us);
  if (clock::now() < wake) std::this_thread::sleep_until(wake);
  while (clock::now() < when) cpu_relax();
}

void ControlWorker::run() {
  using clock = std::chrono::steady_clock;
  if (config_.pacing == Pacing::realtime) make_realtime();
  const auto period = std::chrono::duration_cast<clock::duration>(
      std::chrono::duration<double>(1.0 / config_.rate_hz));
  auto due = clock::now();  // when the next period is due to start
  while (!stopping_.load(std::memory_order_relaxed)) {
    // Attaching new sessions took time that no tick was late for: start the deadlines afresh.
    if (adopt()) due = clock::now();
    if (owned_.empty()) {
      std::unique_lock lock(inbox_mutex_);
      inbox_ready_.wait_for(lock, std::chrono::milliseconds(50),
                            [this] { return stopping_.load() || !inbox_.empty(); });
      due = clock::now();
      continue;
    }
    tick_owned(due, period);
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
    due += period;
    const auto now = clock::now();
    if (now >= due) {
      // Behind: the next period is due already, so it runs at once. Far behind (the machine
      // stalled), the periods in between are skipped rather than burst through, and each is a
      // miss of every session.
      if (now - due > 20 * period) {
        const auto skipped = static_cast<std::uint64_t>((now - due) / period);
        for (const auto& session : owned_) session->timing().add_missed_periods(skipped);
        timing_.add_missed_periods(skipped * owned_.size());
        due += skipped * period;
      }
      continue;
    }
    wait_until(due);
  }
}

}  // namespace bead::engine
