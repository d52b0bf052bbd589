#include "engine/therapy/session_state.hpp"

#include "engine/core/enum_names.hpp"

namespace bead::engine {
namespace {

constexpr EnumNames<SessionState, 7> kStates{
    {"created", "running", "paused", "completed", "stopped", "aborted", "interrupted"}};
constexpr EnumNames<SessionCommand, 5> kCommands{{"start", "pause", "resume", "stop", "estop"}};

}  // namespace

std::string_view to_string(SessionState state) {
  return kStates.name(state);
}
std::optional<SessionState> session_state_from_string(std::string_view name) {
  return kStates.value(name);
}
std::string_view to_string(SessionCommand command) {
  return kCommands.name(command);
}
std::optional<SessionCommand> session_command_from_string(std::string_view name) {
  return kCommands.value(name);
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
