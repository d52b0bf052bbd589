#pragma once

#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "engine/therapy/session.hpp"

namespace bead::testing {

// Everything a session produced, drained from its rings.
struct Recording {
  std::vector<engine::Sample> samples;
  std::vector<engine::TrialRecord> trials;
  std::vector<engine::SessionEvent> events;
};

inline void drain(engine::Session& s, Recording& run) {
  engine::Sample sample;
  while (s.samples().pop(sample)) run.samples.push_back(sample);
  engine::TrialRecord trial;
  while (s.trials().pop(trial)) run.trials.push_back(trial);
  engine::SessionEvent event;
  while (s.events().pop(event)) run.events.push_back(event);
}

// Runs the session (at most max_ticks); `at_tick` may issue commands at given ticks.
template <class F>
Recording run_session(engine::Session& s, F at_tick, std::uint64_t max_ticks = 200'000) {
  Recording run;
  s.attach();
  EXPECT_TRUE(s.request(engine::SessionCommand::start).ok());
  for (std::uint64_t tick = 0; !s.finished() && tick < max_ticks; ++tick) {
    at_tick(s, tick);
    s.tick();
    drain(s, run);
  }
  return run;
}

// FNV-1a over what a sample says of the simulation (time, hand, forces, bead, trial): equal
// hashes, equal runs; a golden constant pins a run down.
inline std::uint64_t sample_hash(const std::vector<engine::Sample>& samples) {
  std::uint64_t h = 1469598103934665603ull;
  auto mix = [&h](const void* p, std::size_t n) {
    const auto* b = static_cast<const unsigned char*>(p);
    for (std::size_t i = 0; i < n; ++i) h = (h ^ b[i]) * 1099511628211ull;
  };
  for (const engine::Sample& s : samples) {
    mix(&s.t_s, sizeof s.t_s);
    mix(s.hand_position.data(), 3 * sizeof(double));
    mix(s.interaction_force.data(), 3 * sizeof(double));
    mix(s.bead_position.data(), 3 * sizeof(double));
    mix(s.command_force.data(), 3 * sizeof(double));
    mix(&s.trial_index, sizeof s.trial_index);
  }
  return h;
}

}  // namespace bead::testing
