#include "server/json/value_excerpt.hpp"

#include <gtest/gtest.h>

#include <string>

namespace bead::server {
namespace {

using nlohmann::json;

TEST(ValueExcerpt, CutsTextAfterFortyCharacters) {
  EXPECT_EQ(excerpt(""), "");
  EXPECT_EQ(excerpt(std::string(40, 'a')), std::string(40, 'a'));
  EXPECT_EQ(excerpt(std::string(41, 'a')), std::string(40, 'a') + "…");
  EXPECT_EQ(excerpt("abcdef", 3), "abc…");
}

TEST(ValueExcerpt, CountsCharactersNotBytes) {
  // "ü" is two bytes, "€" three: a cut never splits one.
  std::string umlauts;
  for (int i = 0; i < 50; ++i) umlauts += "ü";
  const std::string cut = excerpt(umlauts);
  EXPECT_EQ(cut.size(), 40u * 2 + std::string("…").size());
  EXPECT_EQ(excerpt("€€€€", 2), "€€…");
  EXPECT_EQ(excerpt("€€", 2), "€€");
}

TEST(ValueExcerpt, ShowsValuesBoundedBySize) {
  EXPECT_EQ(value_excerpt(json(1.5)), "1.5");
  EXPECT_EQ(value_excerpt(json(-3)), "-3");
  EXPECT_EQ(value_excerpt(json(true)), "true");
  EXPECT_EQ(value_excerpt(json(nullptr)), "null");
  EXPECT_EQ(value_excerpt(json("fast")), "\"fast\"");
  EXPECT_EQ(value_excerpt(json("a\"b")), "\"a\\\"b\"");
  EXPECT_EQ(value_excerpt(json(std::string(100'000, 'z'))), "\"" + std::string(40, 'z') + "…\"");
  EXPECT_EQ(value_excerpt(json::array()), "an array of 0 entries");
  EXPECT_EQ(value_excerpt(json::array({1})), "an array of 1 entry");
  EXPECT_EQ(value_excerpt(json::object({{"a", 1}, {"b", 2}})), "an object of 2 fields");
}

}  // namespace
}  // namespace bead::server
