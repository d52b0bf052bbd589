#pragma once

#include <pthread.h>

#include <string>

namespace bead::engine {

// Names a thread for top -H, perf and gdb (Linux keeps 15 characters).
inline void name_thread(pthread_t thread, const std::string& name) {
  pthread_setname_np(thread, name.substr(0, 15).c_str());
}
inline void name_this_thread(const std::string& name) {
  name_thread(pthread_self(), name);
}

}  // namespace bead::engine
