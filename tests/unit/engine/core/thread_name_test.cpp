#include "engine/core/thread_name.hpp"

#include <gtest/gtest.h>

#include <string>
#include <thread>

namespace bead::engine {
namespace {

std::string name_of(pthread_t thread) {
  char name[16] = {};
  EXPECT_EQ(pthread_getname_np(thread, name, sizeof name), 0);
  return name;
}

TEST(ThreadName, NamesAThreadKeepingFifteenCharacters) {
  std::string seen;
  std::thread t([&] {
    name_this_thread("bead-a-rather-long-name");
    seen = name_of(pthread_self());
  });
  t.join();
  EXPECT_EQ(seen, "bead-a-rather-l");
}

}  // namespace
}  // namespace bead::engine
