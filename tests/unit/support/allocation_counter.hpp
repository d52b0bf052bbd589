#pragma once

// Counts global operator new calls on the calling thread while a ScopedAllocationCount is alive.
// The replacement operator new lives in allocation_counter.cpp and serves the whole test binary.

namespace bead::testing {

class ScopedAllocationCount {
 public:
  ScopedAllocationCount();
  ~ScopedAllocationCount();
  ScopedAllocationCount(const ScopedAllocationCount&) = delete;
  ScopedAllocationCount& operator=(const ScopedAllocationCount&) = delete;
  long count() const;
};

}  // namespace bead::testing
