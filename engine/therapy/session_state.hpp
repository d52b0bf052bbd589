#pragma once

#include <cstdint>
#include <optional>
#include <string_view>

namespace bead::engine {

// Session lifecycle:
//   created -> running <-> paused -> completed | stopped | aborted; interrupted is set at the
//   next start for a session that was running when the process died.
enum class SessionState : std::uint8_t {
  created = 0,
  running = 1,
  paused = 2,
  completed = 3,
  stopped = 4,
  aborted = 5,
  interrupted = 6,
};

enum class SessionCommand : std::uint8_t { start, pause, resume, stop, estop };

std::string_view to_string(SessionState state);
std::optional<SessionState> session_state_from_string(std::string_view name);
std::string_view to_string(SessionCommand command);
std::optional<SessionCommand> session_command_from_string(std::string_view name);
bool is_terminal(SessionState state);

// The state a command leads to from `from`, or nothing when the transition is not allowed.
std::optional<SessionState> transition(SessionState from, SessionCommand command);

}  // namespace bead::engine
