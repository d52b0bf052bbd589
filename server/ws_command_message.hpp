// A command sent over a session's WebSocket: {"command": "start|pause|resume|stop|estop"}.
#pragma once

#include <string_view>

#include "engine/core/result.hpp"
#include "engine/therapy/session_state.hpp"

namespace bead::server {

// "malformed_json" when the text is not a JSON object; "invalid_field" (field "command") when
// the command is missing, not a string or not one of the five.
engine::Result<engine::SessionCommand> parse_ws_command(std::string_view text);

}  // namespace bead::server
