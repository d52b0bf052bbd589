#pragma once

// Wall-clock timestamps as stored in the database: UTC, ISO-8601, whole seconds, 'Z' suffix,
// e.g. "2026-12-14T19:30:00Z". They sort lexicographically in time order.

#include <chrono>
#include <string>

namespace bead::db {

std::string format_utc_iso8601(std::chrono::system_clock::time_point time);
std::string utc_now_iso8601();

}  // namespace bead::db
