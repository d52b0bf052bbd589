#include <ode/ode.h>

#include <mutex>

#include "engine/sim/simulated_haptic_master.hpp"

namespace bead::engine {

void ode_thread_init() {
  static std::once_flag global_init;
  std::call_once(global_init, [] { dInitODE2(0); });
  thread_local bool thread_data_allocated = false;
  if (!thread_data_allocated) {
    thread_data_allocated = dAllocateODEDataForThread(dAllocateMaskAll) != 0;
  }
}

}  // namespace bead::engine
