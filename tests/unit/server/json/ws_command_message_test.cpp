#include "server/json/ws_command_message.hpp"

#include <gtest/gtest.h>

#include <string>
#include <string_view>

namespace bead::server {
namespace {

using engine::SessionCommand;

void expect_error(std::string_view text, std::string_view code, std::string_view field) {
  const auto command = parse_ws_command(text);
  ASSERT_FALSE(command) << text.substr(0, 80);
  EXPECT_EQ(command.error().code, code) << text.substr(0, 80);
  EXPECT_EQ(command.error().field, field) << text.substr(0, 80);
  EXPECT_FALSE(command.error().message.empty());
  EXPECT_LT(command.error().message.size(), 300u) << command.error().message;
}

TEST(WsCommandMessage, ReadsEachCommand) {
  const std::pair<std::string_view, SessionCommand> cases[] = {
      {R"({"command": "start"})", SessionCommand::start},
      {R"({"command": "pause"})", SessionCommand::pause},
      {R"({"command":"resume"})", SessionCommand::resume},
      {R"( {"command": "stop"} )", SessionCommand::stop},
      {R"({"command": "estop", "sent_at": 12.5})", SessionCommand::estop},  // others ignored
  };
  for (const auto& [text, want] : cases) {
    const auto command = parse_ws_command(text);
    ASSERT_TRUE(command) << text << ": " << command.error().message;
    EXPECT_EQ(*command, want) << text;
  }
}

TEST(WsCommandMessage, NotJsonTooDeepDuplicatedOrNotAnObjectIsMalformed) {
  expect_error("", "malformed_json", "");
  expect_error("estop", "malformed_json", "");
  expect_error(R"({"command": "estop")", "malformed_json", "");
  expect_error(R"(["estop"])", "malformed_json", "");
  expect_error(R"("estop")", "malformed_json", "");
  expect_error(std::string(60'000, '[') + std::string(60'000, ']'), "malformed_json", "");
  std::string deep;
  for (int i = 0; i < 60'000; ++i) deep += R"({"command":)";
  expect_error(deep, "malformed_json", "");
  expect_error(R"({"command": "pause", "command": "estop"})", "malformed_json", "command");
}

TEST(WsCommandMessage, AMissingWrongTypedOrUnknownCommandIsAnInvalidField) {
  for (std::string_view text :
       {R"({})", R"({"command": 3})", R"({"command": null})", R"({"command": true})",
        R"({"command": ["estop"]})", R"({"command": {"name": "estop"}})", R"({"command": "ESTOP"})",
        R"({"command": "launch"})", R"({"Command": "estop"})"}) {
    expect_error(text, "invalid_field", "command");
    EXPECT_EQ(parse_ws_command(text).error().message,
              "command must be a string, one of start, pause, resume, stop, estop");
  }
  expect_error(R"({"command": ")" + std::string(60'000, 'x') + R"("})", "invalid_field", "command");
}

}  // namespace
}  // namespace bead::server
