#include "engine/device/replay_device.hpp"

#include <cmath>
#include <utility>

namespace bead::engine {

ReplayDevice::ReplayDevice(const DeviceState& start, std::vector<DeviceState> recording)
    : recording_(std::move(recording)), current_(start) {
  current_.enabled = false;
}

DeviceState ReplayDevice::read() const {
  return current_;
}

void ReplayDevice::step(double dt_s) {
  // Like the simulation: a step of no (or no finite) time moves nothing.
  if (!(dt_s > 0.0) || !std::isfinite(dt_s) || next_ >= recording_.size()) return;
  const bool enabled = current_.enabled;
  current_ = recording_[next_++];
  current_.enabled = enabled;
}

void ReplayDevice::set_enabled(bool enabled) {
  current_.enabled = enabled;
}

}  // namespace bead::engine
