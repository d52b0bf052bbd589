#include "engine/core/error_code.hpp"

#include <array>
#include <ostream>
#include <utility>

namespace bead::engine {
namespace {

constexpr std::array<std::pair<ErrorCode, std::string_view>, 45> kNames{{
    {ErrorCode::invalid_field, "invalid_field"},
    {ErrorCode::missing_field, "missing_field"},
    {ErrorCode::unknown_field, "unknown_field"},
    {ErrorCode::malformed_json, "malformed_json"},
    {ErrorCode::invalid_csv, "invalid_csv"},
    {ErrorCode::no_movement, "no_movement"},
    {ErrorCode::no_samples, "no_samples"},
    {ErrorCode::bad_request, "bad_request"},
    {ErrorCode::body_too_large, "body_too_large"},
    {ErrorCode::header_too_large, "header_too_large"},
    {ErrorCode::method_not_allowed, "method_not_allowed"},
    {ErrorCode::upgrade_required, "upgrade_required"},
    {ErrorCode::not_found, "not_found"},
    {ErrorCode::conflict, "conflict"},
    {ErrorCode::invalid_transition, "invalid_transition"},
    {ErrorCode::patient_disabled, "patient_disabled"},
    {ErrorCode::unauthorized, "unauthorized"},
    {ErrorCode::forbidden, "forbidden"},
    {ErrorCode::too_many_requests, "too_many_requests"},
    {ErrorCode::busy, "busy"},
    {ErrorCode::shutting_down, "shutting_down"},
    {ErrorCode::pdf_unavailable, "pdf_unavailable"},
    {ErrorCode::pdf_failed, "pdf_failed"},
    {ErrorCode::internal_error, "internal_error"},
    {ErrorCode::already_started, "already_started"},
    {ErrorCode::listen_failed, "listen_failed"},
    {ErrorCode::tls_failed, "tls_failed"},
    {ErrorCode::crypto_error, "crypto_error"},
    {ErrorCode::cannot_read, "cannot_read"},
    {ErrorCode::cannot_write, "cannot_write"},
    {ErrorCode::output_exists, "output_exists"},
    {ErrorCode::output_in_use, "output_in_use"},
    {ErrorCode::db_error, "db_error"},
    {ErrorCode::db_busy, "db_busy"},
    {ErrorCode::db_full, "db_full"},
    {ErrorCode::db_constraint, "db_constraint"},
    {ErrorCode::db_foreign_key, "db_foreign_key"},
    {ErrorCode::db_corrupt, "db_corrupt"},
    {ErrorCode::db_cannot_open, "db_cannot_open"},
    {ErrorCode::db_read_only, "db_read_only"},
    {ErrorCode::db_not_bead, "db_not_bead"},
    {ErrorCode::db_not_a_database, "db_not_a_database"},
    {ErrorCode::db_newer_version, "db_newer_version"},
    {ErrorCode::telemetry_corrupt, "telemetry_corrupt"},
    {ErrorCode::telemetry_gap, "telemetry_gap"},
}};

constexpr bool in_enum_order() {
  for (std::size_t i = 0; i < kNames.size(); ++i)
    if (static_cast<std::size_t>(kNames[i].first) != i) return false;
  return true;
}
static_assert(in_enum_order(), "one row per ErrorCode, in the enum's order");

}  // namespace

std::string_view to_string(ErrorCode code) {
  return kNames[static_cast<std::size_t>(code)].second;
}

std::optional<ErrorCode> error_code_from_string(std::string_view name) {
  for (const auto& [code, text] : kNames)
    if (text == name) return code;
  return std::nullopt;
}

std::ostream& operator<<(std::ostream& out, ErrorCode code) {
  return out << to_string(code);
}

}  // namespace bead::engine
