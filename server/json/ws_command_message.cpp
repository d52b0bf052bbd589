#include "server/json/ws_command_message.hpp"

#include <string>

#include "server/json/json_document.hpp"

namespace bead::server {

engine::Result<engine::SessionCommand> parse_ws_command(std::string_view text) {
  auto message = parse_json_document(text, "the message");
  if (!message) return message.error();
  if (!message->is_object())
    return engine::Error{engine::ErrorCode::malformed_json,
                         "the message must be a JSON object such as {\"command\": \"pause\"}", ""};
  const engine::Error wrong = engine::invalid(
      "command", "command must be a string, one of start, pause, resume, stop, estop");
  const auto it = message->find("command");
  if (it == message->end() || !it->is_string()) return wrong;
  const auto command = engine::session_command_from_string(it->get_ref<const std::string&>());
  if (!command) return wrong;
  return *command;
}

}  // namespace bead::server
