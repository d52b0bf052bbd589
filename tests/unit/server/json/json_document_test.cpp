#include "server/json/json_document.hpp"

#include <gtest/gtest.h>

#include <string>
#include <string_view>

namespace bead::server {
namespace {

using nlohmann::json;

// `levels` arrays inside each other, the innermost holding 1: [[[1]]].
std::string nested_arrays(std::size_t levels) {
  return std::string(levels, '[') + "1" + std::string(levels, ']');
}

// `levels` objects inside each other: {"a":{"a":{}}}.
std::string nested_objects(std::size_t levels) {
  std::string text;
  for (std::size_t i = 1; i < levels; ++i) text += R"({"a":)";
  text += "{}";
  text += std::string(levels - 1, '}');
  return text;
}

void expect_too_deep(const engine::Result<json>& result) {
  ASSERT_FALSE(result);
  EXPECT_EQ(result.error().code, "malformed_json");
  EXPECT_EQ(result.error().field, "");
  EXPECT_NE(result.error().message.find("nested deeper than the limit of 64 levels"),
            std::string::npos)
      << result.error().message;
}

TEST(JsonDocument, ValidDocumentsAreParsedAsNlohmannDoes) {
  for (std::string_view text :
       {R"({"username": "t1", "password": "pw"})", R"([1, -2, 3.5, 18446744073709551615])",
        R"({"a": {"b": [true, false, null, "s", {"c": []}]}, "d": {}})", R"("just a string")", "42",
        "null", R"({"ü": "ß", "esc": "\u0000\n\"", "e": 1e-300})", " \n [ ] \t"}) {
    const auto parsed = parse_json_document(text);
    ASSERT_TRUE(parsed) << text << ": " << parsed.error().message;
    EXPECT_EQ(*parsed, json::parse(text)) << text;
    EXPECT_EQ(parsed->dump(), json::parse(text).dump()) << text;  // the same types, too
  }
}

TEST(JsonDocument, Depth64IsAcceptedAnd65Refused) {
  EXPECT_EQ(kMaxJsonDepth, 64u);
  const auto arrays = parse_json_document(nested_arrays(64));
  ASSERT_TRUE(arrays) << arrays.error().message;
  EXPECT_EQ(*arrays, json::parse(nested_arrays(64)));
  const auto objects = parse_json_document(nested_objects(64));
  ASSERT_TRUE(objects) << objects.error().message;
  EXPECT_EQ(*objects, json::parse(nested_objects(64)));
  // Siblings do not add up: many containers at depth 64 are still depth 64.
  const std::string wide = "[" + nested_arrays(63) + "," + nested_arrays(63) + "]";
  EXPECT_TRUE(parse_json_document(wide));

  expect_too_deep(parse_json_document(nested_arrays(65)));
  expect_too_deep(parse_json_document(nested_objects(65)));
  expect_too_deep(parse_json_document("[" + nested_objects(64) + "]"));
}

TEST(JsonDocument, SixtyThousandLevelsAreRefusedWithoutCrashing) {
  expect_too_deep(parse_json_document(nested_arrays(60'000)));
  expect_too_deep(parse_json_document(nested_objects(60'000)));
  // Unterminated too: the parse stops at level 65, before it could see the end is missing.
  expect_too_deep(parse_json_document(std::string(60'000, '[')));
  std::string objects;
  for (int i = 0; i < 60'000; ++i) objects += R"({"a":)";
  expect_too_deep(parse_json_document(objects));
  // Mixed, as a field of a body.
  std::string mixed = R"({"display_name": )";
  for (int i = 0; i < 30'000; ++i) mixed += R"([{"a":)";
  expect_too_deep(parse_json_document(mixed));
}

TEST(JsonDocument, DuplicateKeysAreRefused) {
  const auto top = parse_json_document(R"({"username": "nobody", "username": "t1"})");
  ASSERT_FALSE(top);
  EXPECT_EQ(top.error().code, "malformed_json");
  EXPECT_EQ(top.error().field, "username");
  EXPECT_NE(top.error().message.find(R"(duplicate key "username")"), std::string::npos)
      << top.error().message;

  const auto nested = parse_json_document(
      R"({"plan": {"exercises": [{"kind": "fork"}, {"kind": "fork", "mode": "a", "kind": "x"}]}})");
  ASSERT_FALSE(nested);
  EXPECT_EQ(nested.error().code, "malformed_json");
  EXPECT_EQ(nested.error().field, "plan.exercises[1].kind");
  EXPECT_NE(nested.error().message.find(R"(duplicate key "kind" in plan.exercises[1])"),
            std::string::npos)
      << nested.error().message;

  // The same key in different objects is fine.
  EXPECT_TRUE(parse_json_document(R"({"a": {"a": 1}, "b": [{"a": 1}, {"a": 2}]})"));
}

TEST(JsonDocument, ErrorsBeginWithTheSubject) {
  const auto bad = parse_json_document(R"({"a": )", "the request body");
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().code, "malformed_json");
  EXPECT_EQ(
      bad.error().message.rfind("the request body is not valid JSON: parse error at line 1", 0), 0u)
      << bad.error().message;
  EXPECT_EQ(parse_json_document("[1] x").error().message.rfind("the document is not valid JSON", 0),
            0u);
  EXPECT_FALSE(parse_json_document(""));
  EXPECT_EQ(parse_json_document(nested_arrays(65), "the plan file p.json").error().message,
            "the plan file p.json is nested deeper than the limit of 64 levels of arrays and "
            "objects");
  EXPECT_EQ(parse_json_document(R"({"k": 1, "k": 2})", "the message").error().message,
            R"(the message has a duplicate key "k": an object names each key once)");
}

TEST(JsonDocument, MessagesStayShortWhateverTheInput) {
  const std::string huge(200'000, 'x');
  // An unterminated string: nlohmann's message would repeat all of it.
  const auto unterminated = parse_json_document(R"({"a": ")" + huge);
  ASSERT_FALSE(unterminated);
  EXPECT_LT(unterminated.error().message.size(), 400u) << unterminated.error().message;
  const auto long_number = parse_json_document("1" + std::string(200'000, '0') + "e999999");
  ASSERT_FALSE(long_number);
  EXPECT_LT(long_number.error().message.size(), 400u) << long_number.error().message;
  // A long duplicated key, in a long path.
  const auto key =
      parse_json_document("{\"" + huge + "\": {\"" + huge + "\": 1, \"" + huge + "\": 2}}");
  ASSERT_FALSE(key);
  EXPECT_LT(key.error().message.size(), 400u) << key.error().message;
  EXPECT_LT(key.error().field.size(), 100u) << key.error().field;
  EXPECT_NE(key.error().message.find("…"), std::string::npos);
}

}  // namespace
}  // namespace bead::server
