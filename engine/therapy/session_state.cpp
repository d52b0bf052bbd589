#include "engine/therapy/session_state.hpp"

#include <array>

namespace bead::engine {
namespace {

constexpr std::array<std::string_view, 7> kStateNames = {
    "created", "running", "paused", "completed", "stopped", "aborted", "interrupted"};
constexpr std::array<std::string_view, 5> kCommandNames = {"start", "pause", "resume", "stop",
                                                           "estop"};

}  // namespace

std::string_view to_string(SessionState state) {
  return kStateNames[static_cast<std::size_t>(state)];
}

std::optional<SessionState> session_state_from_string(std::string_view name) {
  for (std::size_t i = 0; i < kStateNames.size(); ++i)
    if (kStateNames[i] == name) return static_cast<SessionState>(i);
  return std::nullopt;
}

std::string_view to_string(SessionCommand command) {
  return kCommandNames[static_cast<std::size_t>(command)];
}

std::optional<SessionCommand> session_command_from_string(std::string_view name) {
  for (std::size_t i = 0; i < kCommandNames.size(); ++i)
    if (kCommandNames[i] == name) return static_cast<SessionCommand>(i);
  return std::nullopt;
}

bool is_terminal(SessionState state) {
  return state == SessionState::completed || state == SessionState::stopped ||
         state == SessionState::aborted || state == SessionState::interrupted;
}

std::optional<SessionState> transition(SessionState from, SessionCommand command) {
  using S = SessionState;
  switch (command) {
    case SessionCommand::start:
      if (from == S::created) return S::running;
      break;
    case SessionCommand::pause:
      if (from == S::running) return S::paused;
      break;
    case SessionCommand::resume:
      if (from == S::paused) return S::running;
      break;
    case SessionCommand::stop:
      if (from == S::running || from == S::paused) return S::stopped;
      break;
    case SessionCommand::estop:
      if (from == S::running || from == S::paused) return S::aborted;
      break;
  }
  return std::nullopt;
}

}  // namespace bead::engine
