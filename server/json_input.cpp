#include "server/json_input.hpp"

#include <fstream>
#include <iostream>
#include <sstream>

namespace bead::server {

engine::Result<nlohmann::json> read_json_input(const std::string& path, const std::string& what) {
  std::stringstream text;
  const std::string source = path == "-" ? "from standard input" : "file " + path;
  if (path == "-") {
    text << std::cin.rdbuf();
  } else {
    std::ifstream in(path);
    if (!in) return engine::Error{"cannot_read", "cannot read the " + what + " " + source, what};
    text << in.rdbuf();
  }
  try {
    return nlohmann::json::parse(text.str());
  } catch (const nlohmann::json::exception& e) {
    // "[json.exception.parse_error.101] parse error at line 1, column 3: ..." without the tag.
    std::string why = e.what();
    if (const auto tag_end = why.find("] "); why.starts_with("[json.") && tag_end != why.npos)
      why = why.substr(tag_end + 2);
    return engine::Error{"malformed_json",
                         "the " + what + " " + source + " is not valid JSON: " + why, what};
  }
}

}  // namespace bead::server
