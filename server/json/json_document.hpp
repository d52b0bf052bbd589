// Every JSON document Bead receives (a request body, a WebSocket message, a file given to the
// command line) is parsed here, within limits that keep a hostile input from exhausting the
// stack: arrays and objects nest at most kMaxJsonDepth levels, and an object names each key once.
#pragma once

#include <cstddef>
#include <nlohmann/json.hpp>
#include <string_view>

#include "engine/core/result.hpp"

namespace bead::server {

// `[]` and `{}` are one level, `[[]]` two; a number, string, true, false or null none.
inline constexpr std::size_t kMaxJsonDepth = 64;

// Parses `text` as one JSON document. Errors have code "malformed_json": the text is not JSON,
// is nested deeper than kMaxJsonDepth (refused on entering level kMaxJsonDepth + 1: the deep
// value is never built), or repeats a key in an object (field: the key's path, "plan.kind").
// Messages begin with `subject` ("the request body is nested deeper than …");
// the first overload's subject is "the document".
engine::Result<nlohmann::json> parse_json_document(std::string_view text);
engine::Result<nlohmann::json> parse_json_document(std::string_view text, std::string_view subject);

}  // namespace bead::server
