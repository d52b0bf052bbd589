#include "server/api/services.hpp"

#include "server/api/exercise_library.hpp"
#include "server/api/session_durations.hpp"

namespace bead::server {

engine::Result<std::unique_ptr<Services>> Services::open(ServiceConfig config) {
  auto store = db::Store::open(config.db_path);
  if (!store) return store.error();
  auto interrupted = store->mark_running_sessions_interrupted();
  if (!interrupted) return interrupted.error();
  auto services = std::make_unique<Services>(config.db_path, std::move(*store),
                                             config.session.robot, *interrupted);
  // Before any thread starts: sessions from before schema version 5 get their durations.
  if (auto filled = services->store.with(
          [&](db::Store& s) { return backfill_session_durations(s, services->plans); });
      !filled)
    return filled.error();
  if (auto shipped = store_shipped_presets(services->store, config.session.robot); !shipped)
    return shipped.error();
  auto sessions = SessionService::open(std::move(config), services->store, services->plans);
  if (!sessions) return sessions.error();
  services->sessions = std::move(*sessions);
  return services;
}

Services::Services(std::string path, db::Store opened, const engine::RobotConfig& robot,
                   int interrupted)
    : db_path(std::move(path)),
      interrupted_at_start(interrupted),
      store(std::move(opened)),
      plans(robot),
      patients(store, plans) {}

}  // namespace bead::server
