#include "server/ws_command_message.hpp"

#include <nlohmann/json.hpp>

namespace bead::server {

engine::Result<engine::SessionCommand> parse_ws_command(std::string_view text) {
  const auto message = nlohmann::json::parse(text, nullptr, false);
  if (message.is_discarded() || !message.is_object())
    return engine::Error{"malformed_json", "a command message must be a JSON object", ""};
  const auto field = message.find("command");
  const auto invalid = engine::Error{
      "invalid_field", "command must be a string, one of start, pause, resume, stop, estop",
      "command"};
  if (field == message.end() || !field->is_string()) return invalid;
  const auto command = engine::session_command_from_string(field->get<std::string>());
  if (!command) return invalid;
  return *command;
}

}  // namespace bead::server
