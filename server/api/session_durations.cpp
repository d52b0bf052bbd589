#include "server/api/session_durations.hpp"

#include <string>
#include <utility>
#include <vector>

#include "server/http/log.hpp"

namespace bead::server {

namespace {

constexpr int kPlansPerPage = 100;

}  // namespace

engine::Result<SessionDurationsFilled> backfill_session_durations(db::Store& store,
                                                                  PlanCache& plans) {
  SessionDurationsFilled filled;
  std::int64_t after_id = 0;
  for (;;) {
    auto page = store.plans_missing_session_durations(after_id, kPlansPerPage);
    if (!page) return page.error();
    if (page->empty()) break;
    std::vector<std::pair<std::int64_t, double>> durations;
    for (const db::PlanRecord& plan : *page) {
      after_id = plan.id;
      auto loaded = plans.get(plan.id, plan.spec_json);
      if (!loaded) {
        ++filled.refused;
        continue;
      }
      durations.emplace_back(plan.id, (*loaded)->schedule.duration_s);
    }
    filled.plans += static_cast<std::int64_t>(durations.size());
    auto sessions = store.fill_session_durations(durations);
    if (!sessions) return sessions.error();
    filled.sessions += *sessions;
  }
  if (filled.sessions > 0 || filled.refused > 0) {
    log_event(filled.refused > 0 ? LogLevel::warn : LogLevel::info, "session_durations_filled",
              {{"sessions", std::to_string(filled.sessions)},
               {"plans", std::to_string(filled.plans)},
               {"plans_refused", std::to_string(filled.refused)},
               {"msg",
                "sessions from before schema version 5 were given their plan's nominal "
                "duration; those of a plan this build refuses have none"}});
  }
  return filled;
}

}  // namespace bead::server
