#include "engine/therapy/session_state.hpp"

#include <gtest/gtest.h>

namespace bead::engine {
namespace {

using C = SessionCommand;
using S = SessionState;

TEST(SessionState, AllowedTransitions) {
  EXPECT_EQ(transition(S::created, C::start), S::running);
  EXPECT_EQ(transition(S::running, C::pause), S::paused);
  EXPECT_EQ(transition(S::paused, C::resume), S::running);
  EXPECT_EQ(transition(S::running, C::stop), S::stopped);
  EXPECT_EQ(transition(S::paused, C::stop), S::stopped);
  EXPECT_EQ(transition(S::running, C::estop), S::aborted);
  EXPECT_EQ(transition(S::paused, C::estop), S::aborted);
}

TEST(SessionState, RefusedTransitions) {
  EXPECT_FALSE(transition(S::running, C::start));
  EXPECT_FALSE(transition(S::created, C::pause));
  EXPECT_FALSE(transition(S::created, C::estop));
  EXPECT_FALSE(transition(S::running, C::resume));
  for (S terminal : {S::completed, S::stopped, S::aborted, S::interrupted}) {
    EXPECT_TRUE(is_terminal(terminal));
    for (C c : {C::start, C::pause, C::resume, C::stop, C::estop})
      EXPECT_FALSE(transition(terminal, c)) << to_string(terminal) << " " << to_string(c);
  }
}

TEST(SessionState, NamesRoundTrip) {
  for (int i = 0; i <= 6; ++i) {
    const auto s = static_cast<S>(i);
    EXPECT_EQ(session_state_from_string(to_string(s)), s);
  }
  EXPECT_FALSE(session_state_from_string("warp"));
  EXPECT_EQ(session_command_from_string("estop"), C::estop);
  EXPECT_FALSE(session_command_from_string("jump"));
}

}  // namespace
}  // namespace bead::engine
