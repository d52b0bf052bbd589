#include "server/json/value_excerpt.hpp"

namespace bead::server {
namespace {

bool starts_character(char c) {
  return (static_cast<unsigned char>(c) & 0xC0) != 0x80;
}

std::string counted(std::size_t n, const char* one, const char* many) {
  return std::to_string(n) + " " + (n == 1 ? one : many);
}

}  // namespace

std::string excerpt(std::string_view text, std::size_t max_characters) {
  std::size_t characters = 0;
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (!starts_character(text[i])) continue;
    if (characters == max_characters) return std::string(text.substr(0, i)) + "…";
    ++characters;
  }
  return std::string(text);
}

std::string value_excerpt(const nlohmann::json& value) {
  switch (value.type()) {
    case nlohmann::json::value_t::string:
      return nlohmann::json(excerpt(value.get_ref<const std::string&>()))
          .dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
    case nlohmann::json::value_t::array:
      return "an array of " + counted(value.size(), "entry", "entries");
    case nlohmann::json::value_t::object:
      return "an object of " + counted(value.size(), "field", "fields");
    case nlohmann::json::value_t::binary:
    case nlohmann::json::value_t::discarded:
      return "no JSON value";
    default:
      return value.dump();  // a number, true, false or null: short
  }
}

}  // namespace bead::server
