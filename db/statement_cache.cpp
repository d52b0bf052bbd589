#include "db/statement_cache.hpp"

namespace bead::db {

StatementCache::~StatementCache() {
  close();
}

sqlite3_stmt* StatementCache::take(std::string_view sql) {
  std::lock_guard lock(mutex_);
  if (closed_) return nullptr;
  const auto it = idle_.find(std::string(sql));
  if (it == idle_.end()) return nullptr;
  sqlite3_stmt* stmt = it->second;
  idle_.erase(it);
  return stmt;
}

void StatementCache::give_back(sqlite3_stmt* stmt) {
  if (stmt == nullptr) return;
  sqlite3_reset(stmt);  // also ends the read it may hold; its error was seen by step()
  sqlite3_clear_bindings(stmt);
  {
    std::lock_guard lock(mutex_);
    const char* sql = sqlite3_sql(stmt);
    if (!closed_ && sql != nullptr && idle_.size() < kMaxIdle) {
      idle_.emplace(sql, stmt);
      return;
    }
  }
  sqlite3_finalize(stmt);
}

void StatementCache::close() {
  std::unordered_multimap<std::string, sqlite3_stmt*> idle;
  {
    std::lock_guard lock(mutex_);
    closed_ = true;
    idle.swap(idle_);
  }
  for (auto& [sql, stmt] : idle) sqlite3_finalize(stmt);
}

std::size_t StatementCache::idle() const {
  std::lock_guard lock(mutex_);
  return idle_.size();
}

}  // namespace bead::db
