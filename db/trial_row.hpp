#pragma once

#include <cstdint>
#include <string>

#include "engine/therapy/sample.hpp"

namespace bead::db {

// A stored trial: its record and the analysis stored with it.
struct TrialRow {
  std::int64_t session_id = 0;
  engine::TrialRecord trial;
  std::string metrics_json = "{}";
  int analysis_version = 0;  // 0: no analysis stored yet
};

}  // namespace bead::db
