// A client's message on /ws/sessions/{id}: {"command": "start" | "pause" | "resume" | "stop" |
// "estop"} (docs/api.md "WebSocket"); other fields are ignored.
#pragma once

#include <string_view>

#include "engine/core/result.hpp"
#include "engine/therapy/session_state.hpp"

namespace bead::server {

// The command of a message. Errors: "malformed_json" when the message is not JSON, nests too
// deep or repeats a key (parse_json_document) or is not an object; "invalid_field" (field
// "command") when the command is missing, not a string or not one of the five.
engine::Result<engine::SessionCommand> parse_ws_command(std::string_view text);

}  // namespace bead::server
