#pragma once

#include <memory>
#include <string>

#include "engine/core/result.hpp"
#include "server/api/patient_service.hpp"
#include "server/api/session_service.hpp"
#include "server/api/shared_store.hpp"
#include "server/json/plan_cache.hpp"

namespace bead::server {

// Bead's application behind the routes: the store and the loaded plans, which the patient and
// the session services share, and the services themselves. Declared in the order they are made
// (and destroyed in reverse: the sessions stop before what they use goes).
struct Services {
  // Opens the database, marks the sessions a crash left running as interrupted, and starts the
  // session service's threads (writer, pump, control workers, watchdog).
  static engine::Result<std::unique_ptr<Services>> open(ServiceConfig config);

  Services(std::string db_path, db::Store store, const engine::RobotConfig& robot, int interrupted);

  const std::string db_path;
  const int interrupted_at_start;  // sessions marked interrupted when the store was opened
  SharedStore store;
  PlanCache plans;
  PatientService patients;
  std::unique_ptr<SessionService> sessions;
};

}  // namespace bead::server
