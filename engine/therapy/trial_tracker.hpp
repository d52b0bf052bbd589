#pragma once

#include <cstdint>
#include <vector>

#include "engine/therapy/movement_schedule.hpp"
#include "engine/therapy/sample.hpp"

namespace bead::engine {

// Measures one trial at a time from the tick's samples. Its buffer is sized once, before the
// first tick (reserve), so accumulating never allocates.
class TrialTracker {
 public:
  void reserve(std::size_t max_ticks_per_trial);
  void begin(const Movement& movement);
  // One running tick inside the current trial's window.
  void add(const Sample& sample);
  // Closes the current trial at its last added sample.
  TrialRecord finish(TrialOutcome outcome);
  bool active() const { return active_; }
  std::int32_t index() const { return record_.index; }
  // The running trial's record, for what the therapy controller decides (selection, stalls).
  TrialRecord& record() { return record_; }

 private:
  std::vector<float> speeds_;
  std::size_t count_ = 0;
  double dt_estimate_s_ = 0.0;
  double first_t_s_ = 0.0;
  double sum_sq_ = 0.0;
  Sample last_;
  bool active_ = false;
  TrialRecord record_;
};

}  // namespace bead::engine
