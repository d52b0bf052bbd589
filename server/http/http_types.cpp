#include "server/http/http_types.hpp"

#include <utility>

namespace bead::server {

std::string dump_json(const nlohmann::json& value) {
  return value.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

Response json_response(http::status status, const nlohmann::json& body) {
  Response res{status, 11};
  res.set(http::field::content_type, "application/json");
  res.body() = dump_json(body);
  return res;
}

nlohmann::json error_object(engine::ErrorCode code, std::string_view message,
                            std::string_view field) {
  nlohmann::json error = {{"code", to_string(code)}, {"message", message}};
  if (!field.empty()) error["field"] = field;
  return error;
}

Response error_response(http::status status, engine::ErrorCode code, std::string_view message,
                        std::string_view field) {
  return json_response(status, nlohmann::json{{"error", error_object(code, message, field)}});
}

Response text_response(http::status status, std::string body, std::string_view content_type) {
  Response res{status, 11};
  res.set(http::field::content_type, content_type);
  res.body() = std::move(body);
  return res;
}

}  // namespace bead::server

namespace bead::server {

namespace {

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

std::string decode_lenient(std::string_view text) {
  if (auto decoded = percent_decode(text, true)) return *std::move(decoded);
  return std::string{text};
}

}  // namespace

std::string_view RouteParams::path_param(std::string_view name) const {
  const auto it = path.find(name);
  return it == path.end() ? std::string_view{} : std::string_view{it->second};
}

std::optional<std::string_view> RouteParams::query_param(std::string_view name) const {
  const auto it = query.find(name);
  if (it == query.end()) return std::nullopt;
  return std::string_view{it->second};
}

std::optional<std::string> percent_decode(std::string_view text, bool plus_is_space) {
  std::string out;
  out.reserve(text.size());
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '%') {
      if (i + 2 >= text.size()) return std::nullopt;
      const int hi = hex_value(text[i + 1]);
      const int lo = hex_value(text[i + 2]);
      if (hi < 0 || lo < 0) return std::nullopt;
      out.push_back(static_cast<char>(hi * 16 + lo));
      i += 2;
    } else if (c == '+' && plus_is_space) {
      out.push_back(' ');
    } else {
      out.push_back(c);
    }
  }
  return out;
}

std::pair<std::string_view, std::string_view> split_target(std::string_view target) {
  const auto q = target.find('?');
  if (q == std::string_view::npos) return {target, std::string_view{}};
  return {target.substr(0, q), target.substr(q + 1)};
}

std::map<std::string, std::string, std::less<>> parse_query(std::string_view query) {
  std::map<std::string, std::string, std::less<>> result;
  while (!query.empty()) {
    const auto amp = query.find('&');
    const std::string_view pair = query.substr(0, amp);
    query = amp == std::string_view::npos ? std::string_view{} : query.substr(amp + 1);
    if (pair.empty()) continue;
    const auto eq = pair.find('=');
    std::string key = decode_lenient(pair.substr(0, eq));
    std::string value =
        eq == std::string_view::npos ? std::string{} : decode_lenient(pair.substr(eq + 1));
    result.insert_or_assign(std::move(key), std::move(value));
  }
  return result;
}

}  // namespace bead::server
