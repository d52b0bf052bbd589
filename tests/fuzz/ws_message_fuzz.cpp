// libFuzzer target: a client's message on /ws/sessions/{id} (docs/fuzzing.md). The bytes are
// parsed by parse_json_document, the parser of every JSON input, and read as a command by
// parse_ws_command. Besides crashes and sanitizer reports, a finding is:
//   - parse_json_document disagreeing with nlohmann::json::parse: a document accepted that
//     nlohmann refuses or reads differently, or a syntax error nlohmann does not see;
//   - an accepted document nested deeper than kMaxJsonDepth, or one refused as too deep that
//     is not;
//   - parse_ws_command disagreeing with what the document says ({"command": "<name>"});
//   - an error without code or message, or with a message or field longer than kMaxErrorBytes
//     (an error that copies the input).
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "engine/core/result.hpp"
#include "engine/therapy/session_state.hpp"
#include "server/http/http_types.hpp"
#include "server/json/json_document.hpp"
#include "server/json/ws_command_message.hpp"

namespace {

using nlohmann::json;
namespace engine = bead::engine;
namespace server = bead::server;

constexpr std::size_t kMaxErrorBytes = 600;

[[noreturn]] void finding(const std::string& what) {
  std::fprintf(stderr, "ws_message_fuzz: %s\n", what.c_str());
  std::fflush(stderr);
  std::abort();
}

void check_error(const engine::Error& e, const char* where) {
  if (to_string(e.code).empty() || e.message.empty())
    finding(std::string(where) + ": an error without code or message");
  if (e.message.size() > kMaxErrorBytes || e.field.size() > kMaxErrorBytes)
    finding(std::string(where) + ": an error of " + std::to_string(e.message.size()) +
            " bytes, field of " + std::to_string(e.field.size()) + ": " + e.message.substr(0, 200));
  // As the WebSocket answers it.
  (void)server::dump_json(server::error_object(e.code, e.message, e.field));
}

// How deep arrays and objects nest in `value`, without recursing (nlohmann's reference parse
// may hold any depth).
std::size_t depth_of(const json& value) {
  std::size_t deepest = 0;
  std::vector<std::pair<const json*, std::size_t>> pending{{&value, 0}};
  while (!pending.empty()) {
    const auto [v, depth] = pending.back();
    pending.pop_back();
    if (!v->is_structured()) continue;
    deepest = std::max(deepest, depth + 1);
    for (const json& child : *v) pending.emplace_back(&child, depth + 1);
  }
  return deepest;
}

bool contains(const std::string& text, std::string_view part) {
  return text.find(part) != std::string::npos;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const auto document = server::parse_json_document(text, "the message");
  const json reference = json::parse(text, nullptr, false);

  if (document) {
    if (reference.is_discarded()) finding("accepted a document nlohmann::json::parse refuses");
    if (depth_of(*document) > server::kMaxJsonDepth) finding("accepted a document nested too deep");
    if (*document != reference) finding("read a document otherwise than nlohmann does");
    (void)server::dump_json(*document);
  } else {
    const engine::Error& e = document.error();
    check_error(e, "parse_json_document");
    if (e.code != engine::ErrorCode::malformed_json)
      finding("parse_json_document's code is " + std::string(to_string(e.code)));
    if (contains(e.message, "is not valid JSON") && !reference.is_discarded())
      finding("refused as not JSON a document nlohmann reads: " + e.message);
    if (contains(e.message, "nested deeper") && !reference.is_discarded() &&
        depth_of(reference) <= server::kMaxJsonDepth)
      finding("refused as too deep a document that is not: " + e.message);
    if (!contains(e.message, "nested deeper") && !contains(e.message, "duplicate key") &&
        !contains(e.message, "is not valid JSON"))
      finding("an error of parse_json_document that says none of its three reasons: " + e.message);
  }

  const auto command = server::parse_ws_command(text);
  if (!command) check_error(command.error(), "parse_ws_command");
  if (!document) {
    if (command || command.error().message != document.error().message)
      finding("parse_ws_command does not pass on the document's error");
    return 0;
  }
  if (!document->is_object()) {
    if (command || command.error().code != "malformed_json")
      finding("a message that is not an object is not malformed_json");
    return 0;
  }
  const auto it = document->find("command");
  const auto expected = it != document->end() && it->is_string()
                            ? engine::session_command_from_string(it->get<std::string>())
                            : std::nullopt;
  if (expected) {
    if (!command || *command != *expected) finding("a valid command is not read as itself");
  } else if (command || command.error().code != "invalid_field" ||
             command.error().field != "command") {
    finding("a message without a valid command is not invalid_field command");
  }
  return 0;
}
