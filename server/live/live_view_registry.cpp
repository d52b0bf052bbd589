#include "server/live/live_view_registry.hpp"

#include <algorithm>

namespace bead::server {

void LiveViewRegistry::prune(Views& views, Clock::time_point now) {
  auto& list = views.open;
  list.erase(std::remove_if(list.begin(), list.end(), [](const auto& w) { return w.expired(); }),
             list.end());
  while (!views.reserved.empty() && now - views.reserved.front() >= handshake_time)
    views.reserved.pop_front();
}

int LiveViewRegistry::open_count(const std::string& user) {
  std::lock_guard lock(mutex_);
  const auto it = by_user_.find(user);
  if (it == by_user_.end()) return 0;
  prune(it->second, Clock::now());
  return static_cast<int>(it->second.open.size() + it->second.reserved.size());
}

bool LiveViewRegistry::reserve(const std::string& user, int max, Clock::time_point now) {
  std::lock_guard lock(mutex_);
  auto& views = by_user_[user];
  prune(views, now);
  if (static_cast<int>(views.open.size() + views.reserved.size()) >= max) return false;
  views.reserved.push_back(now);
  return true;
}

bool LiveViewRegistry::add(const std::shared_ptr<WsConnection>& connection, int max) {
  if (!connection->principal()) return true;
  std::lock_guard lock(mutex_);
  auto& views = by_user_[connection->principal()->user];
  prune(views, Clock::now());
  if (!views.reserved.empty()) views.reserved.pop_front();
  if (static_cast<int>(views.open.size() + views.reserved.size()) >= max) return false;
  views.open.push_back(connection);
  return true;
}

void LiveViewRegistry::remove(const WsConnection& connection) {
  if (!connection.principal()) return;
  std::lock_guard lock(mutex_);
  const auto it = by_user_.find(connection.principal()->user);
  if (it == by_user_.end()) return;
  auto& list = it->second.open;
  list.erase(std::remove_if(list.begin(), list.end(),
                            [&](const auto& w) {
                              const auto strong = w.lock();
                              return !strong || strong.get() == &connection;
                            }),
             list.end());
  if (list.empty() && it->second.reserved.empty()) by_user_.erase(it);
}

int LiveViewRegistry::close_for(const std::string& user, const std::string& token_id) {
  std::vector<std::shared_ptr<WsConnection>> closing;
  {
    std::lock_guard lock(mutex_);
    const auto it = by_user_.find(user);
    if (it == by_user_.end()) return 0;
    for (const auto& w : it->second.open) {
      auto strong = w.lock();
      if (strong && (token_id.empty() || strong->principal()->token_id == token_id))
        closing.push_back(std::move(strong));
    }
  }
  for (const auto& c : closing) c->close();
  return static_cast<int>(closing.size());
}

}  // namespace bead::server
