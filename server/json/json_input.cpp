#include "server/json/json_input.hpp"

#include <fstream>
#include <iostream>
#include <sstream>

#include "server/json/json_document.hpp"

namespace bead::server {

engine::Result<nlohmann::json> read_json_input(const std::string& path, const std::string& what) {
  std::stringstream text;
  const std::string source = path == "-" ? "from standard input" : "file " + path;
  if (path == "-") {
    text << std::cin.rdbuf();
  } else {
    std::ifstream in(path);
    if (!in)
      return engine::Error{engine::ErrorCode::cannot_read, "cannot read the " + what + " " + source,
                           what};
    text << in.rdbuf();
  }
  auto document = parse_json_document(text.str(), "the " + what + " " + source);
  if (!document) return engine::Error{document.error().code, document.error().message, what};
  return document;
}

}  // namespace bead::server
