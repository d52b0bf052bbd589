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
  nlohmann::json j = nlohmann::json::parse(text.str(), nullptr, false);
  if (j.is_discarded())
    return engine::Error{"malformed_json", "the " + what + " " + source + " is not valid JSON",
                         what};
  return j;
}

}  // namespace bead::server
