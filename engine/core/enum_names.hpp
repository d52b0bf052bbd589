#pragma once

#include <array>
#include <optional>
#include <string_view>

namespace bead::engine {

// An enum whose values are 0, 1, ... N-1 and their names, in order: the name of a value, and
// the value of a name.
template <typename Enum, std::size_t N>
struct EnumNames {
  std::array<std::string_view, N> names;

  std::string_view name(Enum value) const { return names[static_cast<std::size_t>(value)]; }
  std::optional<Enum> value(std::string_view text) const {
    for (std::size_t i = 0; i < N; ++i)
      if (names[i] == text) return static_cast<Enum>(i);
    return std::nullopt;
  }
};

}  // namespace bead::engine
