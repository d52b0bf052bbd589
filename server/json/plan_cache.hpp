#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "engine/core/result.hpp"
#include "engine/device/robot_config.hpp"
#include "engine/therapy/loaded_plan.hpp"

namespace bead::server {

// Stored plans (rows of `plans`) loaded for one robot, each read, checked and expanded once.
// A plan row never changes and a server's robot is fixed, so the loaded plan of a row is the
// same for the life of the process: every read of a session, its start, its paths and the
// saved-plan list use it. Holds the `capacity` plans used last. Any thread.
class PlanCache {
 public:
  using Loaded = std::shared_ptr<const engine::LoadedPlan>;

  explicit PlanCache(engine::RobotConfig robot, std::size_t capacity = 64);

  // The plan of row `plan_id`, stored as `plan_json`; the Error (field under "plan") of a plan
  // this build refuses.
  engine::Result<Loaded> get(std::int64_t plan_id, const std::string& plan_json);
  // A plan just checked and stored as row `plan_id`.
  void put(std::int64_t plan_id, engine::LoadedPlan plan);

  const engine::RobotConfig& robot() const { return robot_; }

 private:
  struct Entry {
    engine::Result<Loaded> plan;
    std::uint64_t used = 0;
  };
  void keep(std::int64_t plan_id, engine::Result<Loaded> plan);

  const engine::RobotConfig robot_;
  const std::size_t capacity_;
  std::mutex mutex_;
  std::map<std::int64_t, Entry> entries_;
  std::uint64_t clock_ = 0;  // guarded by mutex_
};

// The schedule of a plan the cache gave, null for one this build refuses.
inline const engine::MovementSchedule* schedule_of(const engine::Result<PlanCache::Loaded>& plan) {
  return plan ? &(*plan)->schedule : nullptr;
}

}  // namespace bead::server
