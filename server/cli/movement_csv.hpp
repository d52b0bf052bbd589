#pragma once

#include <istream>
#include <string>

#include "engine/analysis/kinematics.hpp"
#include "engine/core/result.hpp"

namespace bead::server {

// Reads a recorded movement: CSV with a header naming the columns t, x, y, z (seconds, metres;
// other columns are ignored), one row per sample, uniformly sampled in increasing time. Every
// problem is an Error naming the line ("line 7: y is not a number: 'abc'").
engine::Result<engine::SampledPath> read_movement_csv(std::istream& in);

}  // namespace bead::server
