#pragma once

#include <Eigen/Core>
#include <string>

namespace bead::engine {

// The shortest text that reads back as the same double ("2", "0.1", "1e-07"), for messages.
std::string number_text(double value);
// With `digits` decimals ("0.480"), and a point as "[0.190, 0.106, 0.000]" (mm in metres).
std::string fixed_text(double value, int digits);
std::string point_text(const Eigen::Vector3d& p);

}  // namespace bead::engine
