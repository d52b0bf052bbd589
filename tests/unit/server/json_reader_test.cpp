#include "server/json_reader.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <string>
#include <string_view>
#include <vector>

namespace bead::server {
namespace {

using nlohmann::json;

TEST(JsonReaderFiniteNumber, AcceptsNumbersIncludingIntegers) {
  const json j = json::parse(
      R"({"f": 1.25, "i": 3, "neg": -7, "big": 18446744073709551615, "tiny": -1e-300,
          "zero": 0})");
  JsonReader r(j, "spec");
  EXPECT_EQ(r.finite_number("f", std::nullopt), 1.25);
  EXPECT_EQ(r.finite_number("i", std::nullopt), 3.0);
  EXPECT_EQ(r.finite_number("neg", 5.0), -7.0);
  EXPECT_EQ(r.finite_number("big", std::nullopt), 18446744073709551615.0);
  EXPECT_EQ(r.finite_number("tiny", std::nullopt), -1e-300);
  EXPECT_EQ(r.finite_number("zero", 4.0), 0.0);  // present: not the fallback
  EXPECT_TRUE(r.ok()) << r.error()->message;
}

TEST(JsonReaderFiniteNumber, RejectsWhatIsNotAFiniteNumber) {
  const json cases[] = {json("1"),
                        json(true),
                        json(false),
                        json::array({1}),
                        json::object({{"v", 1}}),
                        json(std::numeric_limits<double>::infinity()),
                        json(std::numeric_limits<double>::quiet_NaN())};
  for (const json& value : cases) {
    json j = json::object();
    j["x"] = value;
    JsonReader r(j, "spec");
    const double got = r.finite_number("x", 2.5);
    ASSERT_FALSE(r.ok()) << value.dump();
    EXPECT_EQ(got, 2.5) << value.dump();  // the fallback after a failure
    EXPECT_EQ(r.error()->field, "spec.x");
    EXPECT_EQ(r.error()->code, "invalid_field");
    EXPECT_EQ(r.error()->message.rfind("spec.x must be a finite number", 0), 0u)
        << r.error()->message;
  }
  // The message shows what it got.
  const json j = json::parse(R"({"x": "fast"})");
  JsonReader r(j, "");
  r.finite_number("x", std::nullopt);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error()->field, "x");
  EXPECT_NE(r.error()->message.find("\"fast\""), std::string::npos) << r.error()->message;
}

TEST(JsonReaderFiniteNumber, FallbackWhenAbsentOrNull) {
  const json j = json::parse(R"({"n": null})");
  JsonReader r(j, "spec");
  EXPECT_EQ(r.finite_number("missing", 0.75), 0.75);
  EXPECT_EQ(r.finite_number("n", -2.0), -2.0);
  EXPECT_TRUE(r.ok());
}

TEST(JsonReaderFiniteNumber, RequiredWithoutAFallback) {
  const json j = json::parse(R"({"other": 1})");
  JsonReader r(j, "spec.time_map");
  EXPECT_EQ(r.finite_number("b_per_s", std::nullopt), 0.0);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error()->field, "spec.time_map.b_per_s");
  EXPECT_EQ(r.error()->code, "missing_field");
  EXPECT_EQ(r.error()->message, "spec.time_map.b_per_s is required");

  const json n = json::parse(R"({"b": null})");
  JsonReader null_reader(n, "");
  null_reader.finite_number("b", std::nullopt);
  ASSERT_FALSE(null_reader.ok());
  EXPECT_EQ(null_reader.error()->field, "b");
  EXPECT_EQ(null_reader.error()->code, "missing_field");
}

TEST(JsonReaderAdopt, TakesAnErrorWhenItHasNone) {
  const json j = json::object();
  JsonReader r(j, "spec");
  const engine::Error nested{"invalid_field", "spec.from.v must be an array", "spec.from.v"};
  r.adopt(nested);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error()->field, "spec.from.v");
  EXPECT_EQ(r.error()->code, "invalid_field");
  EXPECT_EQ(r.error()->message, "spec.from.v must be an array");  // as it was, not re-prefixed
}

TEST(JsonReaderAdopt, KeepsTheFirstError) {
  const json j = json::parse(R"({"a": "x"})");
  JsonReader r(j, "");
  r.finite_number("a", std::nullopt);
  ASSERT_FALSE(r.ok());
  const engine::Error first = *r.error();
  EXPECT_EQ(first.field, "a");

  r.adopt(engine::Error{"missing_field", "b.c is required", "b.c"});
  EXPECT_EQ(r.error()->field, "a");
  EXPECT_EQ(r.error()->message, first.message);
  EXPECT_EQ(r.error()->code, first.code);

  // And an adopted error is itself kept over later ones.
  const json none = json::object();  // the reader keeps a reference: no temporaries
  JsonReader s(none, "");
  s.adopt(engine::Error{"unknown_field", "first", "one"});
  s.adopt(engine::Error{"unknown_field", "second", "two"});
  s.fail("three", "invalid_field", "third");
  s.finite_number("absent", std::nullopt);
  EXPECT_EQ(s.error()->field, "one");
  EXPECT_EQ(s.error()->message, "first");
}

TEST(JsonReaderOnly, VectorRejectsUnknownFields) {
  const json j = json::parse(R"({"kind": "tau7", "height_m": 0.1})");
  JsonReader r(j, "spec");
  const std::vector<std::string_view> known{"kind", "from", "to"};
  r.only(known);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error()->field, "spec.height_m");
  EXPECT_EQ(r.error()->code, "unknown_field");
  const std::string& m = r.error()->message;
  EXPECT_EQ(m.rfind("spec.height_m is not a known field", 0), 0u) << m;
  EXPECT_NE(m.find("kind, from, to"), std::string::npos) << m;  // the known ones are listed
}

TEST(JsonReaderOnly, VectorAcceptsKnownFields) {
  const json j = json::parse(R"({"kind": "tau7", "mid_velocity_ratio": 1})");
  std::vector<std::string_view> known{"kind", "from", "to"};
  {
    JsonReader r(j, "spec");
    r.only(known);
    EXPECT_FALSE(r.ok());
  }
  known.push_back("mid_velocity_ratio");  // built up at run time, as per kind
  JsonReader r(j, "spec");
  r.only(known);
  EXPECT_TRUE(r.ok()) << r.error()->message;
  EXPECT_EQ(r.finite_number("mid_velocity_ratio", std::nullopt), 1.0);

  // An empty object passes any list, even an empty one.
  const json nothing = json::object();
  JsonReader empty(nothing, "");
  empty.only(std::vector<std::string_view>{});
  EXPECT_TRUE(empty.ok());
  // A reader of a non-object fails once, for the object, not for its "fields".
  const json not_object = json::array({1, 2});
  JsonReader arr(not_object, "spec");
  arr.only(std::vector<std::string_view>{"kind"});
  ASSERT_FALSE(arr.ok());
  EXPECT_EQ(arr.error()->field, "spec");
  EXPECT_EQ(arr.error()->message, "spec must be a JSON object");
}

TEST(JsonReaderOnly, InitializerListAgreesWithVector) {
  const json j = json::parse(R"({"a": 1, "zzz": 2})");
  JsonReader list_reader(j, "p");
  list_reader.only({"a", "b"});
  JsonReader vector_reader(j, "p");
  vector_reader.only(std::vector<std::string_view>{"a", "b"});
  ASSERT_FALSE(list_reader.ok());
  ASSERT_FALSE(vector_reader.ok());
  EXPECT_EQ(list_reader.error()->field, "p.zzz");
  EXPECT_EQ(vector_reader.error()->field, "p.zzz");
  EXPECT_EQ(list_reader.error()->message, vector_reader.error()->message);
}

}  // namespace
}  // namespace bead::server
