#include "server/json/plan_cache.hpp"

#include <algorithm>
#include <nlohmann/json.hpp>
#include <utility>

#include "server/json/plan_json.hpp"

namespace bead::server {

PlanCache::PlanCache(engine::RobotConfig robot, std::size_t capacity)
    : robot_(std::move(robot)), capacity_(std::max<std::size_t>(1, capacity)) {}

engine::Result<PlanCache::Loaded> PlanCache::get(std::int64_t plan_id,
                                                 const std::string& plan_json) {
  {
    std::lock_guard lock(mutex_);
    if (auto it = entries_.find(plan_id); it != entries_.end()) {
      it->second.used = ++clock_;
      return it->second.plan;
    }
  }
  // Loaded outside the lock: a long plan takes milliseconds to check. Two readers of one new
  // row may both load it; the second keeps its copy.
  auto loaded = load_plan_json(nlohmann::json::parse(plan_json, nullptr, false), "plan", robot_);
  engine::Result<Loaded> result =
      loaded
          ? engine::Result<Loaded>(std::make_shared<const engine::LoadedPlan>(std::move(*loaded)))
          : engine::Result<Loaded>(loaded.error());
  keep(plan_id, result);
  return result;
}

void PlanCache::put(std::int64_t plan_id, engine::LoadedPlan plan) {
  keep(plan_id, Loaded(std::make_shared<const engine::LoadedPlan>(std::move(plan))));
}

void PlanCache::keep(std::int64_t plan_id, engine::Result<Loaded> plan) {
  std::lock_guard lock(mutex_);
  if (entries_.size() >= capacity_ && !entries_.contains(plan_id)) {
    const auto oldest = std::min_element(
        entries_.begin(), entries_.end(),
        [](const auto& a, const auto& b) { return a.second.used < b.second.used; });
    entries_.erase(oldest);
  }
  entries_.insert_or_assign(plan_id, Entry{std::move(plan), ++clock_});
}

}  // namespace bead::server
