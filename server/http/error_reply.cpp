#include "server/http/error_reply.hpp"

namespace bead::server {

using engine::Error;
using engine::ErrorCode;

http::status status_for(const Error& e) {
  switch (e.code) {
    case ErrorCode::invalid_field:
    case ErrorCode::missing_field:
    case ErrorCode::unknown_field:
      return http::status::unprocessable_entity;
    case ErrorCode::malformed_json:
    case ErrorCode::bad_request:
      return http::status::bad_request;
    case ErrorCode::body_too_large:
      return http::status::payload_too_large;
    case ErrorCode::header_too_large:
      return http::status::request_header_fields_too_large;
    case ErrorCode::method_not_allowed:
      return http::status::method_not_allowed;
    case ErrorCode::upgrade_required:
      return http::status::upgrade_required;
    case ErrorCode::not_found:
      return http::status::not_found;
    case ErrorCode::conflict:
    case ErrorCode::invalid_transition:
    case ErrorCode::patient_disabled:
      return http::status::conflict;
    case ErrorCode::unauthorized:
      return http::status::unauthorized;
    case ErrorCode::forbidden:
      return http::status::forbidden;
    case ErrorCode::too_many_requests:
      return http::status::too_many_requests;
    case ErrorCode::busy:
    case ErrorCode::shutting_down:
    case ErrorCode::pdf_unavailable:
      return http::status::service_unavailable;
    // What the server or its storage failed at, not what the client asked for.
    case ErrorCode::invalid_csv:
    case ErrorCode::no_movement:
    case ErrorCode::no_samples:
    case ErrorCode::pdf_failed:
    case ErrorCode::internal_error:
    case ErrorCode::already_started:
    case ErrorCode::listen_failed:
    case ErrorCode::tls_failed:
    case ErrorCode::crypto_error:
    case ErrorCode::cannot_read:
    case ErrorCode::cannot_write:
    case ErrorCode::output_exists:
    case ErrorCode::output_in_use:
    case ErrorCode::db_error:
    case ErrorCode::db_busy:
    case ErrorCode::db_full:
    case ErrorCode::db_constraint:
    case ErrorCode::db_foreign_key:
    case ErrorCode::db_corrupt:
    case ErrorCode::db_cannot_open:
    case ErrorCode::db_read_only:
    case ErrorCode::db_not_bead:
    case ErrorCode::db_not_a_database:
    case ErrorCode::db_newer_version:
    case ErrorCode::telemetry_corrupt:
    case ErrorCode::telemetry_gap:
      return http::status::internal_server_error;
  }
  return http::status::internal_server_error;
}

Response error_reply(const Error& e) {
  return error_response(status_for(e), e.code, e.message, e.field);
}

}  // namespace bead::server
