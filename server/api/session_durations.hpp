// Sessions stored before schema version 5 (db/migrations.hpp) have no nominal duration on their
// row; lists of sessions show the row's (docs/architecture.md "Plans"). When the server opens a
// database it fills them in once: each plan that such sessions run is laid out once, for the
// server's robot, and its duration given to all of them.
#pragma once

#include <cstdint>

#include "db/store.hpp"
#include "engine/core/result.hpp"
#include "server/json/plan_cache.hpp"

namespace bead::server {

struct SessionDurationsFilled {
  std::int64_t sessions = 0;  // sessions given their plan's duration
  std::int64_t plans = 0;     // plans laid out for them
  std::int64_t refused = 0;   // plans this build refuses: their sessions keep none
};

// Gives every session without duration_s its plan's nominal duration (MovementSchedule::
// duration_s), the plans loaded through `plans` (the server's cache, for its robot), 100 plans
// per transaction. A plan this build refuses leaves its sessions without one (and is counted).
// Logs what it did, when it did anything. Nothing to do once the sessions of a file have theirs
// (it reads one empty partial index then).
engine::Result<SessionDurationsFilled> backfill_session_durations(db::Store& store,
                                                                  PlanCache& plans);

}  // namespace bead::server
