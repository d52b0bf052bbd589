// The application on a database file, as `bead serve` opens it, with one realtime worker.
#pragma once

#include <gtest/gtest.h>

#include <memory>
#include <string>

#include "server/api/services.hpp"

namespace bead::server::testing {

inline std::unique_ptr<Services> open_services(const std::string& db_path) {
  ServiceConfig config;
  config.db_path = db_path;
  config.runner.realtime_workers = 1;
  auto services = Services::open(config);
  EXPECT_TRUE(services.ok()) << (services.ok() ? "" : services.error().message);
  return services.ok() ? std::move(*services) : nullptr;
}

}  // namespace bead::server::testing
