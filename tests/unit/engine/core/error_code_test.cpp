#include "engine/core/error_code.hpp"

#include <gtest/gtest.h>

#include <set>
#include <string>

namespace bead::engine {
namespace {

TEST(ErrorCode, EveryCodeHasItsOwnNameAndReadsBack) {
  std::set<std::string_view> names;
  const auto last = static_cast<int>(ErrorCode::telemetry_gap);
  for (int i = 0; i <= last; ++i) {
    const auto code = static_cast<ErrorCode>(i);
    const std::string_view name = to_string(code);
    EXPECT_FALSE(name.empty()) << i;
    EXPECT_TRUE(names.insert(name).second) << "two codes named " << name;
    EXPECT_EQ(error_code_from_string(name), code) << name;
  }
  EXPECT_EQ(to_string(ErrorCode::invalid_field), "invalid_field");
  EXPECT_EQ(to_string(ErrorCode::not_found), "not_found");
  EXPECT_EQ(error_code_from_string("no_such_code"), std::nullopt);
}

TEST(ErrorCode, ComparesWithItsName) {
  EXPECT_TRUE(ErrorCode::busy == "busy");
  EXPECT_FALSE(ErrorCode::busy == "shutting_down");
}

}  // namespace
}  // namespace bead::engine
