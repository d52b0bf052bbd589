#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "engine/core/result.hpp"

namespace bead::server {

// Reads and parses a JSON document from a file, or from standard input when `path` is "-".
// `what` names the document in errors ("plan", "spec"), which are parse_json_document's
// (code "malformed_json", field `what`) or "cannot_read".
engine::Result<nlohmann::json> read_json_input(const std::string& path, const std::string& what);

}  // namespace bead::server
