#include "server/http/internal_error.hpp"

#include <gtest/gtest.h>

#include <cstdio>

#include "server/api/route_helpers.hpp"
#include "server/http/log.hpp"

namespace bead::server {
namespace {

using nlohmann::json;

TEST(InternalError, A500KeepsItsDetailInTheLogAndGivesTheClientTheRequestId) {
  std::FILE* log = std::tmpfile();
  set_log_stream(log);
  const Reply failed = error_reply(
      engine::Error{engine::ErrorCode::db_error,
                    "INSERT INTO patients failed: disk I/O error (/var/lib/bead/bead.db)", ""});
  const Reply shown = without_internal_detail(failed, "abc-1", "POST", "/api/patients");
  set_log_stream(nullptr);
  EXPECT_EQ(shown.result(), http::status::internal_server_error);
  const json body = json::parse(shown.body());
  EXPECT_EQ(body["error"]["code"], "internal_error");
  EXPECT_EQ(body["error"]["request_id"], "abc-1");
  EXPECT_EQ(shown.body().find("INSERT"), std::string::npos);
  EXPECT_EQ(shown.body().find("/var/lib"), std::string::npos);
  std::rewind(log);
  char line[4096] = {};
  const std::size_t n = std::fread(line, 1, sizeof line - 1, log);
  std::fclose(log);
  const std::string text(line, n);
  EXPECT_NE(text.find("request_id=abc-1"), std::string::npos) << text;
  EXPECT_NE(text.find("INSERT INTO patients"), std::string::npos) << text;
}

TEST(InternalError, AnswersTheClientCanActOnPassUnchanged) {
  for (const auto& error :
       {engine::Error{engine::ErrorCode::not_found, "patient 3 does not exist", "id"},
        engine::Error{engine::ErrorCode::busy, "the server is busy", ""},
        engine::Error{engine::ErrorCode::invalid_field, "duration_s must be > 0", "x"}}) {
    const Reply reply = error_reply(error);
    const Reply shown = without_internal_detail(reply, "abc-2", "GET", "/x");
    EXPECT_EQ(shown.body(), reply.body()) << error.code;
    EXPECT_EQ(shown.result(), reply.result()) << error.code;
  }
}

}  // namespace
}  // namespace bead::server
