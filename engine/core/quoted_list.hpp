#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace bead::engine {

// The names for a message: "\"left\", \"right\" or \"unknown\"".
inline std::string quoted_list(const std::vector<std::string_view>& names) {
  std::string text;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (i > 0) text += i + 1 == names.size() ? " or " : ", ";
    text += "\"" + std::string(names[i]) + "\"";
  }
  return text;
}

}  // namespace bead::engine
