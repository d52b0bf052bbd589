#include "server/cli/movement_csv.hpp"

#include <gtest/gtest.h>

#include <sstream>

namespace bead::server {
namespace {

engine::Error csv_error(const std::string& text) {
  std::istringstream in(text);
  auto r = read_movement_csv(in);
  EXPECT_FALSE(r.ok()) << text;
  return r.ok() ? engine::Error{} : r.error();
}

const char* kRows = "0,0,0,0\n0.01,0.001,0,0\n0.02,0.002,0,0\n0.03,0.003,0,0\n0.04,0.004,0,0\n";

TEST(MovementCsv, ReadsUniformSamplesByColumnName) {
  std::istringstream in(std::string("z,t,extra,x,y\n") +
                        "0,0.5,9,1,2\n0,0.51,9,1.1,2\n0,0.52,9,1.2,2\n" +
                        "0,0.53,9,1.3,2\n0,0.54,9,1.4,2\n");
  auto path = read_movement_csv(in);
  ASSERT_TRUE(path.ok()) << path.error().message;
  ASSERT_EQ(path->positions.size(), 5u);
  EXPECT_DOUBLE_EQ(path->t0_s, 0.5);
  EXPECT_NEAR(path->dt_s, 0.01, 1e-12);
  EXPECT_EQ(path->positions[2], Eigen::Vector3d(1.2, 2, 0));
}

TEST(MovementCsv, BadFilesNameTheLineAndTheProblem) {
  const auto missing = csv_error(std::string("t,x,y\n") + kRows);
  EXPECT_NE(missing.message.find("line 1: the header has no column 'z'"), std::string::npos)
      << missing.message;
  const auto text = csv_error("t,x,y,z\n0,0,0,0\n0.01,abc,0,0\n");
  EXPECT_NE(text.message.find("line 3: x is not a finite number: 'abc'"), std::string::npos)
      << text.message;
  const auto few = csv_error("t,x,y,z\n0,0,0,0\n0.01,0,0,0\n");
  EXPECT_NE(few.message.find("2 samples; a movement needs at least 5"), std::string::npos)
      << few.message;
  const auto backwards = csv_error("t,x,y,z\n0,0,0,0\n0.01,0,0,0\n0.005,0,0,0\n");
  EXPECT_NE(backwards.message.find("line 4: t = 0.005 s does not increase"), std::string::npos)
      << backwards.message;
  const auto uneven = csv_error("t,x,y,z\n0,0,0,0\n0.01,0,0,0\n0.02,0,0,0\n0.04,0,0,0\n");
  EXPECT_NE(uneven.message.find("line 5: the sampling is not uniform"), std::string::npos)
      << uneven.message;
  const auto short_row = csv_error("t,x,y,z\n0,0,0\n");
  EXPECT_NE(short_row.message.find("line 2: has 3 cells; column 'z' is missing"), std::string::npos)
      << short_row.message;
  EXPECT_EQ(csv_error("").code, "invalid_csv");
}

}  // namespace
}  // namespace bead::server
