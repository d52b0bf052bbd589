#include "server/http/http_types.hpp"

#include <gtest/gtest.h>

namespace bead::server {
namespace {

using nlohmann::json;

TEST(HttpTypes, ErrorResponseHasTheSharedShape) {
  const auto res =
      error_response(http::status::unprocessable_entity, engine::ErrorCode::invalid_field,
                     "duration_s must be > 0", "plan.exercises[0].duration_s");
  EXPECT_EQ(res.result(), http::status::unprocessable_entity);
  EXPECT_EQ(res[http::field::content_type], "application/json");
  EXPECT_EQ(json::parse(res.body()), (json{{"error",
                                            {{"code", "invalid_field"},
                                             {"message", "duration_s must be > 0"},
                                             {"field", "plan.exercises[0].duration_s"}}}}));
}

TEST(HttpTypes, ErrorResponseOmitsAnEmptyField) {
  const auto res =
      error_response(http::status::not_found, engine::ErrorCode::not_found, "no such patient");
  EXPECT_EQ(json::parse(res.body()),
            (json{{"error", {{"code", "not_found"}, {"message", "no such patient"}}}}));
}

TEST(HttpTypes, JsonAndTextResponses) {
  const auto j = json_response(http::status::created, {{"id", 1}});
  EXPECT_EQ(j.result(), http::status::created);
  EXPECT_EQ(j.body(), R"({"id":1})");
  const auto t = text_response(http::status::ok, "a,b\n", "text/csv; charset=utf-8");
  EXPECT_EQ(t[http::field::content_type], "text/csv; charset=utf-8");
  EXPECT_EQ(t.body(), "a,b\n");
}

TEST(HttpTypes, DumpJsonReplacesInvalidUtf8) {
  EXPECT_NO_THROW(dump_json(json{{"s", std::string{"\xff"}}}));
}

TEST(HttpTypes, PercentDecode) {
  EXPECT_EQ(percent_decode("a%20b%2Fc"), "a b/c");
  EXPECT_EQ(percent_decode("a+b"), "a+b");
  EXPECT_EQ(percent_decode("a+b", true), "a b");
  EXPECT_EQ(percent_decode("%e2%82%AC"), "\xe2\x82\xac");
  EXPECT_FALSE(percent_decode("%4"));
  EXPECT_FALSE(percent_decode("%zz"));
  EXPECT_FALSE(percent_decode("abc%"));
}

TEST(HttpTypes, SplitTargetAndParseQuery) {
  const auto [path, query] = split_target("/api/x?format=csv&b=1");
  EXPECT_EQ(path, "/api/x");
  EXPECT_EQ(query, "format=csv&b=1");
  EXPECT_EQ(split_target("/only").second, "");

  const auto q = parse_query("a=1&b=x%20y+z&c&a=2&&bad=%zz&k%3D=v%26");
  EXPECT_EQ(q.at("a"), "2");
  EXPECT_EQ(q.at("b"), "x y z");
  EXPECT_EQ(q.at("c"), "");
  EXPECT_EQ(q.at("bad"), "%zz");
  EXPECT_EQ(q.at("k="), "v&");
  EXPECT_EQ(q.size(), 5u);
}

TEST(HttpTypes, RouteParamsAccessors) {
  RouteParams p;
  p.path["id"] = "7";
  p.query["format"] = "csv";
  EXPECT_EQ(p.path_param("id"), "7");
  EXPECT_EQ(p.path_param("nope"), "");
  EXPECT_EQ(p.query_param("format"), "csv");
  EXPECT_FALSE(p.query_param("nope"));
}

}  // namespace
}  // namespace bead::server
