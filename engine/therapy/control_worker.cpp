#include "engine/therapy/control_worker.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/prctl.h>

#include <algorithm>
#include <chrono>
#include <string>
#include <thread>

#include "engine/core/thread_name.hpp"
#include "engine/sim/simulated_haptic_master.hpp"

namespace bead::engine {

namespace {

// Further behind than this, a session's missed periods are skipped rather than burst through.
constexpr std::int64_t kMaxCatchUp = 20;

}  // namespace

ControlWorker::ControlWorker(ControlWorkerConfig config, WorkerGroup* group)
    : config_(config), group_(config.pacing == Pacing::realtime ? group : nullptr) {
  owned_.reserve(config_.max_sessions);
  inbox_.reserve(config_.max_sessions);
  adopting_.reserve(config_.max_sessions);
  order_.reserve(config_.max_sessions);
  rest_.reserve(config_.max_sessions);
  std::optional<std::size_t> place = group_ ? group_->join(this) : std::nullopt;
  if (!place) {
    own_group_ = std::make_unique<WorkerGroup>(1, WorkerGroup::period_of(config_.rate_hz));
    group_ = own_group_.get();
    place = group_->join(this);
  }
  cover_order_.reserve(config_.max_sessions);
  cover_rest_.reserve(config_.max_sessions);
  try {
    thread_ = std::thread([this] { config_.pacing == Pacing::fast ? run_fast() : run(); });
  } catch (...) {
    group_->withdraw(this);  // the peers must not read a worker that never was
    throw;
  }
  name_thread(thread_.native_handle(), config_.pacing == Pacing::fast
                                           ? std::string("bead-fast")
                                           : "bead-rt" + std::to_string(place.value_or(0)));
}

// The first worker of a group to go stops them all: each may be reading the others.
ControlWorker::~ControlWorker() {
  group_->stop_all();
}

void WorkerGroup::stop_all() {
  if (all_stopped_) return;
  all_stopped_ = true;
  for (std::size_t i = 0; i < size(); ++i) worker(i)->stop();
}

void ControlWorker::stop() {
  {
    std::lock_guard lock(inbox_mutex_);
    stopping_.store(true);
  }
  inbox_ready_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void ControlWorker::add(std::shared_ptr<Session> session) {
  load_.fetch_add(1, std::memory_order_relaxed);
  {
    std::lock_guard lock(inbox_mutex_);
    inbox_.push_back(std::move(session));
  }
  inbox_ready_.notify_one();
}

void ControlWorker::adopt() {
  if (adopting_.empty()) {
    {
      std::unique_lock lock(inbox_mutex_, std::try_to_lock);
      if (!lock.owns_lock() || inbox_.empty()) return;
      adopting_.swap(inbox_);
    }
    // Building a device takes a while: done outside the lock so add() never waits on it (and,
    // in a group, with this worker's period unfinished, so a peer ticks its sessions meanwhile).
    for (auto& session : adopting_) session->attach();
  }
  // Into owned_ when no peer is reading it; else next period.
  if (roster_busy_.exchange(true, std::memory_order_acquire)) return;
  // A new session's first tick is for the period under way.
  const std::int64_t last = group_->period_at(std::chrono::steady_clock::now()) - 1;
  for (auto& session : adopting_) {
    if (config_.pacing == Pacing::realtime) session->claim().set_last(last);
    owned_.push_back(std::move(session));
  }
  roster_busy_.store(false, std::memory_order_release);
  adopting_.clear();
}

void ControlWorker::drop_finished() {
  // The telemetry pump still holds a finished session, so none is freed here.
  if (std::none_of(owned_.begin(), owned_.end(), [](const auto& s) { return s->finished(); }))
    return;
  if (roster_busy_.exchange(true, std::memory_order_acquire)) return;  // a peer covers: later
  const auto before = owned_.size();
  std::erase_if(owned_, [](const std::shared_ptr<Session>& s) { return s->finished(); });
  load_.fetch_sub(before - owned_.size(), std::memory_order_relaxed);
  roster_busy_.store(false, std::memory_order_release);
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

void ControlWorker::tick_one(Session& session, std::int64_t p,
                             std::chrono::steady_clock::time_point& t) {
  const auto start = t;
  session.tick();
  t = std::chrono::steady_clock::now();
  const std::int64_t duration = ns(t - start);
  const std::int64_t lateness = ns(start - group_->start_of(p));
  const bool missed = t > group_->start_of(p + 1);
  session.timing().record(lateness, duration, missed);
  timing_.record(lateness, duration, missed);
}

int ControlWorker::tick_through(Session& session, std::int64_t k,
                                std::chrono::steady_clock::time_point& t,
                                std::chrono::steady_clock::time_point until) {
  PeriodClaim& claim = session.claim();
  if (!claim.try_acquire()) return 0;  // another worker is ticking it now
  std::int64_t last = claim.last();
  if (k - last > kMaxCatchUp) {
    // Far behind (the machine stalled): each period not ticked is a miss.
    const auto skipped = static_cast<std::uint64_t>(k - 1 - last);
    session.timing().add_missed_periods(skipped);
    timing_.add_missed_periods(skipped);
    last = k - 1;
  }
  int ticks = 0;
  for (; last < k && t < until; ++ticks) tick_one(session, ++last, t);
  claim.set_last(last);
  claim.release();
  return ticks;
}

void ControlWorker::tick_period(std::int64_t k, bool woke) {
  // One clock read per tick: a tick ends when the next one starts.
  auto t = std::chrono::steady_clock::now();
  if (woke) wake_lateness_.record(ns(t - group_->start_of(k)));
  tick_order(owned_, order_, rest_);
  for (Session* session : order_)
    tick_through(*session, k, t, std::chrono::steady_clock::time_point::max());
  done_period_.store(k, std::memory_order_release);
  periods_.fetch_add(1, std::memory_order_relaxed);
}

void ControlWorker::cover(ControlWorker& peer, std::int64_t k,
                          std::chrono::steady_clock::time_point period_end) {
  if (peer.roster_busy_.exchange(true, std::memory_order_acquire)) return;
  tick_order(peer.owned_, cover_order_, cover_rest_);
  // Within this period only: past its end this worker's own sessions are due, and the peer,
  // awake again, would find the sessions held here.
  auto t = std::chrono::steady_clock::now();
  std::uint64_t ticks = 0;
  for (Session* session : cover_order_) {
    if (t >= period_end) break;
    ticks += static_cast<std::uint64_t>(tick_through(*session, k, t, period_end));
  }
  peer.roster_busy_.store(false, std::memory_order_release);
  covered_ticks_.store(covered_ticks_.load(std::memory_order_relaxed) + ticks,
                       std::memory_order_relaxed);
}

bool ControlWorker::peers_have_sessions() const {
  for (std::size_t i = 0; i < group_->size(); ++i) {
    const ControlWorker* peer = group_->worker(i);
    if (peer != this && peer->load() > 0) return true;
  }
  return false;
}

void ControlWorker::cover_peers(std::int64_t k) {
  if (config_.cover_at >= 1.0 || group_->size() < 2) return;
  using clock = std::chrono::steady_clock;
  const auto cover_from =
      group_->start_of(k) + std::chrono::duration_cast<clock::duration>(
                                group_->period() * std::max(0.0, config_.cover_at));
  const auto period_end = group_->start_of(k + 1);
  for (bool waited = false;; waited = true) {
    const auto now = clock::now();
    if (now >= period_end) return;  // this worker is late itself: its own sessions first
    bool wait = false;
    for (std::size_t i = 0; i < group_->size(); ++i) {
      ControlWorker* peer = group_->worker(i);
      if (peer == this || peer->load() == 0 ||
          peer->done_period_.load(std::memory_order_acquire) >= k)
        continue;
      if (now < cover_from)
        wait = true;
      else
        cover(*peer, k, period_end);
    }
    if (!wait || waited) return;
    wait_until(cover_from);
  }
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
  ode_thread_init();  // a peer's sessions may be ticked here before any of this worker's own
  make_realtime();
  std::int64_t k = group_->period_at(clock::now());  // the period to tick next
  bool woke = false;  // slept until period k's start (not behind, not just started)
  while (!stopping_.load(std::memory_order_relaxed)) {
    adopt();
    if (owned_.empty() && adopting_.empty() && !peers_have_sessions()) {
      std::unique_lock lock(inbox_mutex_);
      inbox_ready_.wait_for(lock, std::chrono::milliseconds(50),
                            [this] { return stopping_.load() || !inbox_.empty(); });
      k = group_->period_at(clock::now());
      woke = false;
      continue;
    }
    tick_period(k, woke);
    cover_peers(k);
    drop_finished();
    ++k;
    const auto now = clock::now();
    const auto due = group_->start_of(k);
    if (now >= due) {
      // Behind: the next period is due already, so it runs at once. Far behind, the periods in
      // between are skipped (tick_through counts them as misses of each session).
      if (now - due > kMaxCatchUp * group_->period()) k = group_->period_at(now);
      woke = false;
      continue;
    }
    wait_until(due);
    woke = true;
  }
}

void ControlWorker::run_fast() {
  while (!stopping_.load(std::memory_order_relaxed)) {
    adopt();
    if (owned_.empty()) {
      std::unique_lock lock(inbox_mutex_);
      inbox_ready_.wait_for(lock, std::chrono::milliseconds(50),
                            [this] { return stopping_.load() || !inbox_.empty(); });
      continue;
    }
    for (const auto& session : owned_) {
      if (!session->has_ring_room()) continue;
      const auto start = std::chrono::steady_clock::now();
      session->tick();
      const std::int64_t duration = ns(std::chrono::steady_clock::now() - start);
      session->timing().record_unpaced(duration);
      timing_.record_unpaced(duration);
    }
    periods_.fetch_add(1, std::memory_order_relaxed);
    drop_finished();
    // Every session waiting for its consumer: let it catch up.
    if (std::none_of(owned_.begin(), owned_.end(),
                     [](const auto& session) { return session->has_ring_room(); }))
      std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
}

}  // namespace bead::engine
