#include "db/clock.hpp"

#include <ctime>

namespace bead::db {

std::string format_utc_iso8601(std::chrono::system_clock::time_point time) {
  const std::time_t seconds =
      std::chrono::system_clock::to_time_t(std::chrono::floor<std::chrono::seconds>(time));
  std::tm utc{};
  gmtime_r(&seconds, &utc);
  char buffer[32];
  const std::size_t n = std::strftime(buffer, sizeof buffer, "%Y-%m-%dT%H:%M:%SZ", &utc);
  return std::string(buffer, n);
}

std::string utc_now_iso8601() {
  return format_utc_iso8601(std::chrono::system_clock::now());
}

}  // namespace bead::db
