#include "engine/therapy/sample_replay.hpp"

#include <utility>

namespace bead::engine {

std::unique_ptr<ReplayDevice> replay_of(const std::vector<Sample>& samples,
                                        const Eigen::Vector3d& start_m) {
  DeviceState start;
  start.position = start_m;
  std::vector<DeviceState> recording;
  recording.reserve(samples.size());
  for (const Sample& s : samples) {
    DeviceState state;
    state.position = s.hand_position;
    state.velocity = s.hand_velocity;
    state.interaction_force = s.interaction_force;
    recording.push_back(state);
  }
  return std::make_unique<ReplayDevice>(start, std::move(recording));
}

}  // namespace bead::engine
