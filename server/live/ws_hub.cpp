#include "server/live/ws_hub.hpp"

#include <algorithm>
#include <utility>

namespace bead::server {

void WsHub::track_locked(const std::shared_ptr<WsConnection>& connection) {
  fold_locked();
  auto counters = connection->counters();
  if (!counters) return;
  if (std::find(counters_.begin(), counters_.end(), counters) == counters_.end()) {
    counters_.push_back(std::move(counters));
  }
}

void WsHub::prune_locked(std::vector<Entry>& entries) {
  entries.erase(std::remove_if(entries.begin(), entries.end(),
                               [](const Entry& e) { return e.connection.expired(); }),
                entries.end());
}

void WsHub::subscribe(std::int64_t topic, const std::shared_ptr<WsConnection>& connection) {
  if (!connection) return;
  std::lock_guard lock{mutex_};
  auto& entries = topics_[topic];
  prune_locked(entries);
  const bool present = std::any_of(entries.begin(), entries.end(),
                                   [&](const Entry& e) { return e.key == connection.get(); });
  if (!present) entries.push_back(Entry{connection, connection.get()});
  track_locked(connection);
}

void WsHub::unsubscribe(std::int64_t topic, const WsConnection& connection) {
  std::lock_guard lock{mutex_};
  const auto it = topics_.find(topic);
  if (it == topics_.end()) return;
  auto& entries = it->second;
  entries.erase(std::remove_if(
                    entries.begin(), entries.end(),
                    [&](const Entry& e) { return e.key == &connection || e.connection.expired(); }),
                entries.end());
  if (entries.empty()) topics_.erase(it);
}

void WsHub::unsubscribe_all(const WsConnection& connection) {
  std::lock_guard lock{mutex_};
  for (auto it = topics_.begin(); it != topics_.end();) {
    auto& entries = it->second;
    entries.erase(std::remove_if(entries.begin(), entries.end(),
                                 [&](const Entry& e) {
                                   return e.key == &connection || e.connection.expired();
                                 }),
                  entries.end());
    it = entries.empty() ? topics_.erase(it) : std::next(it);
  }
}

std::size_t WsHub::publish(std::int64_t topic, std::shared_ptr<const std::string> frame,
                           bool droppable) {
  if (!frame) return 0;
  std::vector<std::shared_ptr<WsConnection>> targets;
  {
    std::lock_guard lock{mutex_};
    const auto it = topics_.find(topic);
    if (it == topics_.end()) return 0;
    auto& entries = it->second;
    targets.reserve(entries.size());
    bool expired = false;
    for (const auto& e : entries) {
      if (auto c = e.connection.lock()) {
        targets.push_back(std::move(c));
      } else {
        expired = true;
      }
    }
    if (expired) prune_locked(entries);
    if (entries.empty()) topics_.erase(it);
  }
  for (const auto& c : targets) c->send(frame, droppable);
  return targets.size();
}

std::size_t WsHub::subscriber_count(std::int64_t topic) {
  std::lock_guard lock{mutex_};
  const auto it = topics_.find(topic);
  if (it == topics_.end()) return 0;
  prune_locked(it->second);
  const auto n = it->second.size();
  if (n == 0) topics_.erase(it);
  return n;
}

void WsHub::fold_locked() const {
  for (auto it = counters_.begin(); it != counters_.end();) {
    const auto& c = **it;
    if (c.finished.load()) {
      retired_sent_ += c.sent.load();
      retired_dropped_ += c.dropped.load();
      it = counters_.erase(it);
    } else {
      ++it;
    }
  }
}

std::size_t WsHub::open_connections() const {
  std::lock_guard lock{mutex_};
  fold_locked();
  return counters_.size();
}

std::uint64_t WsHub::frames_sent() const {
  std::lock_guard lock{mutex_};
  fold_locked();
  std::uint64_t total = retired_sent_;
  for (const auto& c : counters_) total += c->sent.load();
  return total;
}

std::uint64_t WsHub::frames_dropped() const {
  std::lock_guard lock{mutex_};
  fold_locked();
  std::uint64_t total = retired_dropped_;
  for (const auto& c : counters_) total += c->dropped.load();
  return total;
}

}  // namespace bead::server
