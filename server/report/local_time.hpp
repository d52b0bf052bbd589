#pragma once

#include <string>

namespace bead::server {

// A stored UTC time ("2026-12-21T21:08:01Z", as the database keeps them) as a clinic reads it:
// in the server's local time zone, with the zone ("2026-12-21 22:08 CET"). Anything else is
// returned as it is.
std::string local_time_text(const std::string& utc_iso8601);

}  // namespace bead::server
