#include "server/json/json_csv.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace bead::server {
namespace {

TEST(JsonCsv, FlattensNestedObjectsAndArrays) {
  const nlohmann::json value = {{"a", 1},
                                {"pmv", {{"time_s", 0.25}, {"position", {0.1, -0.2, 0.0}}}},
                                {"none", nullptr},
                                {"ok", true},
                                {"name", "x, y"}};
  std::vector<CsvCell> cells;
  flatten_json("", value, cells);
  const std::vector<CsvCell> expected = {{"a", "1"},
                                         {"name", "x, y"},
                                         {"none", ""},
                                         {"ok", "true"},
                                         {"pmv_position", "0.1;-0.2;0"},
                                         {"pmv_time_s", "0.25"}};
  EXPECT_EQ(cells, expected);
}

TEST(JsonCsv, QuotesFieldsThatNeedIt) {
  EXPECT_EQ(csv_field("plain"), "plain");
  EXPECT_EQ(csv_field("a,b"), "\"a,b\"");
  EXPECT_EQ(csv_field("say \"hi\""), "\"say \"\"hi\"\"\"");
  EXPECT_EQ(csv_field("two\nlines"), "\"two\nlines\"");
}

TEST(JsonCsv, NumbersAreShortestExactAndNonFiniteIsEmpty) {
  std::string out;
  append_number(out, 0.1);
  out += '|';
  append_number(out, std::numeric_limits<double>::quiet_NaN());
  out += '|';
  append_number(out, 1e-300);
  EXPECT_EQ(out, "0.1||1e-300");
}

}  // namespace
}  // namespace bead::server
