// Every error code Bead answers with, and its name in one table (error_code.cpp): the name is
// what clients see ("code" in an error body, docs/api.md "Errors").
#pragma once

#include <cstdint>
#include <iosfwd>
#include <optional>
#include <string_view>

namespace bead::engine {

enum class ErrorCode : std::uint8_t {
  // The input
  invalid_field,
  missing_field,
  unknown_field,
  malformed_json,
  invalid_csv,
  no_movement,
  no_samples,
  bad_request,
  body_too_large,
  header_too_large,
  method_not_allowed,
  upgrade_required,
  // What is stored, and who may see it
  not_found,
  conflict,
  invalid_transition,
  patient_disabled,
  unauthorized,
  forbidden,
  too_many_requests,
  // The server's state
  busy,
  shutting_down,
  pdf_unavailable,
  pdf_failed,
  internal_error,
  already_started,
  listen_failed,
  tls_failed,
  crypto_error,
  // Files and the database
  cannot_read,
  cannot_write,
  output_exists,
  output_in_use,
  db_error,
  db_busy,
  db_full,
  db_constraint,
  db_foreign_key,
  db_corrupt,
  db_cannot_open,
  db_read_only,
  db_not_bead,
  db_not_a_database,
  db_newer_version,
  telemetry_corrupt,
  telemetry_gap,
};

std::string_view to_string(ErrorCode code);
std::optional<ErrorCode> error_code_from_string(std::string_view name);

// A code is its name where one is compared with text (tests, the wire).
inline bool operator==(ErrorCode code, std::string_view name) {
  return to_string(code) == name;
}
std::ostream& operator<<(std::ostream& out, ErrorCode code);

}  // namespace bead::engine
