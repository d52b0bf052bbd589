#pragma once

#include <Eigen/Core>
#include <memory>
#include <vector>

#include "engine/device/replay_device.hpp"
#include "engine/therapy/sample.hpp"

namespace bead::engine {

// A session's recorded telemetry as a device: the end effector starts at rest at `start_m` (the
// recorded session's home), and each step moves on to the next sample's hand position, velocity
// and interaction force (the device's state after that sample's tick).
std::unique_ptr<ReplayDevice> replay_of(const std::vector<Sample>& samples,
                                        const Eigen::Vector3d& start_m);

}  // namespace bead::engine
