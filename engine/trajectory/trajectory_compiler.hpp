#pragma once

#include <string>
#include <vector>

#include "engine/core/result.hpp"
#include "engine/trajectory/trajectory_segment.hpp"
#include "engine/trajectory/trajectory_spec.hpp"

namespace bead::engine {

// Checks a spec and flattens it into segments in order, the first absolute and every later one
// relative (nested superpositions are flattened with their start times added). Every rejection
// names the field by its path under `path` and says why.
Result<std::vector<TrajectorySegment>> compile_trajectory(const TrajectorySpec& spec,
                                                          const std::string& path);

}  // namespace bead::engine
