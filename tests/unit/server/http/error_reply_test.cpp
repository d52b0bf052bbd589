#include "server/http/error_reply.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

namespace bead::server {
namespace {

using engine::Error;
using engine::ErrorCode;

TEST(ErrorReply, ClientErrorsAre4xxAndTheServersOwn5xx) {
  EXPECT_EQ(status_for(Error{ErrorCode::invalid_field, "m", "f"}),
            http::status::unprocessable_entity);
  EXPECT_EQ(status_for(Error{ErrorCode::missing_field, "m", "f"}),
            http::status::unprocessable_entity);
  EXPECT_EQ(status_for(Error{ErrorCode::malformed_json, "m", ""}), http::status::bad_request);
  EXPECT_EQ(status_for(Error{ErrorCode::not_found, "m", ""}), http::status::not_found);
  EXPECT_EQ(status_for(Error{ErrorCode::invalid_transition, "m", ""}), http::status::conflict);
  EXPECT_EQ(status_for(Error{ErrorCode::patient_disabled, "m", ""}), http::status::conflict);
  EXPECT_EQ(status_for(Error{ErrorCode::unauthorized, "m", ""}), http::status::unauthorized);
  EXPECT_EQ(status_for(Error{ErrorCode::forbidden, "m", ""}), http::status::forbidden);
  EXPECT_EQ(status_for(Error{ErrorCode::too_many_requests, "m", ""}),
            http::status::too_many_requests);
  EXPECT_EQ(status_for(Error{ErrorCode::busy, "m", ""}), http::status::service_unavailable);
  EXPECT_EQ(status_for(Error{ErrorCode::db_busy, "m", ""}), http::status::internal_server_error);
  EXPECT_EQ(status_for(Error{ErrorCode::internal_error, "m", ""}),
            http::status::internal_server_error);
}

TEST(ErrorReply, TheBodyNamesTheCodeMessageAndField) {
  const Response r = error_reply(Error{ErrorCode::invalid_field, "must be a number", "rest_s"});
  EXPECT_EQ(r.result(), http::status::unprocessable_entity);
  const auto body = nlohmann::json::parse(r.body());
  EXPECT_EQ(body["error"]["code"], "invalid_field");
  EXPECT_EQ(body["error"]["message"], "must be a number");
  EXPECT_EQ(body["error"]["field"], "rest_s");
}

}  // namespace
}  // namespace bead::server
