// Received text and values as error messages show them: cut short, so that an error never
// copies or serialises an input of unbounded size.
#pragma once

#include <cstddef>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

namespace bead::server {

inline constexpr std::size_t kExcerptCharacters = 40;

// The first `max_characters` characters (UTF-8 code points, never a part of one) of `text`,
// followed by "…" when there were more.
std::string excerpt(std::string_view text, std::size_t max_characters = kExcerptCharacters);

// A received JSON value for "(got …)": a number, true, false or null as JSON, a string quoted
// and cut as excerpt does, an array or an object by its size alone ("an array of 3 entries").
std::string value_excerpt(const nlohmann::json& value);

}  // namespace bead::server
