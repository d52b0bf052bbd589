#include "engine/therapy/field_for_people.hpp"

#include <cctype>
#include <vector>

namespace bead::engine {
namespace {

// "targets" -> "target", "new_target" -> "new target".
std::string words(std::string name, bool singular) {
  if (singular && name.size() > 1 && name.back() == 's') name.pop_back();
  for (char& c : name)
    if (c == '_') c = ' ';
  return name;
}

}  // namespace

std::string field_for_people(const std::string& path) {
  // The path's parts, each "name" or "name[index]".
  std::vector<std::string> parts;
  std::size_t start = 0;
  while (start <= path.size()) {
    const std::size_t dot = path.find('.', start);
    parts.push_back(path.substr(start, dot == std::string::npos ? std::string::npos : dot - start));
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  std::string text;
  std::string pending;  // names without an index join the next one: "launch position"
  for (std::size_t i = 0; i < parts.size(); ++i) {
    const std::string& part = parts[i];
    if (i == 0 && part == "plan") continue;
    const std::size_t open = part.find('[');
    std::string piece;
    if (open != std::string::npos && part.back() == ']') {
      const std::string index = part.substr(open + 1, part.size() - open - 2);
      bool numeric = !index.empty();
      for (char c : index) numeric = numeric && std::isdigit(static_cast<unsigned char>(c));
      if (!numeric) return path;
      piece = words(part.substr(0, open), true) + " " + std::to_string(std::stoul(index) + 1);
    } else {
      piece = words(part, false);
    }
    if (open == std::string::npos && i + 1 < parts.size()) {
      pending += piece + " ";
      continue;
    }
    if (!text.empty()) text += ", ";
    text += pending + piece;
    pending.clear();
  }
  if (text.empty()) return path;
  text[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(text[0])));
  return text;
}

}  // namespace bead::engine
