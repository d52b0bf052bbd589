#include "server/json/json_reader.hpp"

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
  const engine::Error nested{engine::ErrorCode::invalid_field, "spec.from.v must be an array",
                             "spec.from.v"};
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

  r.adopt(engine::Error{engine::ErrorCode::missing_field, "b.c is required", "b.c"});
  EXPECT_EQ(r.error()->field, "a");
  EXPECT_EQ(r.error()->message, first.message);
  EXPECT_EQ(r.error()->code, first.code);

  // And an adopted error is itself kept over later ones.
  const json none = json::object();  // the reader keeps a reference: no temporaries
  JsonReader s(none, "");
  s.adopt(engine::Error{engine::ErrorCode::unknown_field, "first", "one"});
  s.adopt(engine::Error{engine::ErrorCode::unknown_field, "second", "two"});
  s.fail("three", engine::ErrorCode::invalid_field, "third");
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

// A received value is never echoed whole: a field of the wrong type holding a huge string (or a
// huge unknown key) gives a message of a few dozen characters, the value cut to an excerpt.
TEST(JsonReaderMessages, AHugeValueInAWrongTypedFieldGivesAShortMessage) {
  const std::string huge(1'000'000, 'x');
  json j = json::object();
  j["kind"] = huge;
  j["duration_s"] = huge;
  j["list"] = json::array();
  for (int i = 0; i < 100'000; ++i) j["list"].push_back(huge.substr(0, 10));

  JsonReader finite(j, "spec");
  finite.finite_number("duration_s", std::nullopt);
  ASSERT_FALSE(finite.ok());
  EXPECT_EQ(finite.error()->field, "spec.duration_s");
  EXPECT_LT(finite.error()->message.size(), 120u) << finite.error()->message;
  EXPECT_NE(finite.error()->message.find("(got \"" + std::string(40, 'x') + "…\")"),
            std::string::npos)
      << finite.error()->message;

  JsonReader choice(j, "spec");
  choice.one_of("kind", std::nullopt, {"min_jerk", "quintic"});
  ASSERT_FALSE(choice.ok());
  EXPECT_LT(choice.error()->message.size(), 160u) << choice.error()->message;

  JsonReader list(j, "spec");
  list.one_of("list", std::nullopt, {"min_jerk"});
  ASSERT_FALSE(list.ok());
  EXPECT_NE(list.error()->message.find("(got an array of 100000 entries)"), std::string::npos)
      << list.error()->message;

  JsonReader number(j, "spec");
  number.number("duration_s", std::nullopt, 0.0, 1.0);
  ASSERT_FALSE(number.ok());
  EXPECT_LT(number.error()->message.size(), 100u) << number.error()->message;

  json keyed = json::object();
  keyed[huge] = 1;
  JsonReader unknown(keyed, "spec");
  unknown.only({"kind"});
  ASSERT_FALSE(unknown.ok());
  EXPECT_EQ(unknown.error()->code, "unknown_field");
  EXPECT_EQ(unknown.error()->field, "spec." + std::string(40, 'x') + "…");
  EXPECT_LT(unknown.error()->message.size(), 160u) << unknown.error()->message;
}

TEST(JsonReaderMessages, ShortValuesAreShownWhole) {
  const json j = json::parse(R"({"kind": "zigzag", "n": [1, 2], "o": {"a": 1}, "b": true})");
  JsonReader r(j, "");
  r.one_of("kind", std::nullopt, {"min_jerk"});
  EXPECT_EQ(r.error()->message, R"(kind must be one of "min_jerk" (got "zigzag"))");
  JsonReader a(j, "");
  a.finite_number("n", std::nullopt);
  EXPECT_EQ(a.error()->message, "n must be a finite number (got an array of 2 entries)");
  JsonReader o(j, "");
  o.finite_number("o", std::nullopt);
  EXPECT_EQ(o.error()->message, "o must be a finite number (got an object of 1 field)");
  JsonReader b(j, "");
  b.finite_number("b", std::nullopt);
  EXPECT_EQ(b.error()->message, "b must be a finite number (got true)");
}

}  // namespace
}  // namespace bead::server
