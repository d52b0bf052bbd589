#include "server/report/local_time.hpp"

#include <cstdio>
#include <ctime>

namespace bead::server {

std::string local_time_text(const std::string& utc_iso8601) {
  std::tm utc{};
  char zulu = 0;
  int consumed = 0;
  if (std::sscanf(utc_iso8601.c_str(), "%4d-%2d-%2dT%2d:%2d:%2d%c%n", &utc.tm_year, &utc.tm_mon,
                  &utc.tm_mday, &utc.tm_hour, &utc.tm_min, &utc.tm_sec, &zulu, &consumed) != 7 ||
      zulu != 'Z' || static_cast<std::size_t>(consumed) != utc_iso8601.size())
    return utc_iso8601;
  utc.tm_year -= 1900;
  utc.tm_mon -= 1;
  const std::time_t t = timegm(&utc);
  std::tm local{};
  if (t == static_cast<std::time_t>(-1) || localtime_r(&t, &local) == nullptr) return utc_iso8601;
  char text[64];
  if (std::strftime(text, sizeof text, "%Y-%m-%d %H:%M %Z", &local) == 0) return utc_iso8601;
  return text;
}

}  // namespace bead::server
