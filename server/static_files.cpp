#include "server/static_files.hpp"

#include <array>
#include <fstream>
#include <iterator>
#include <optional>
#include <system_error>
#include <utility>

namespace bead::server {

namespace {

struct TypeEntry {
  std::string_view extension;
  std::string_view type;
};

constexpr std::array<TypeEntry, 17> kTypes{{
    {".html", "text/html; charset=utf-8"},
    {".htm", "text/html; charset=utf-8"},
    {".js", "text/javascript; charset=utf-8"},
    {".mjs", "text/javascript; charset=utf-8"},
    {".css", "text/css; charset=utf-8"},
    {".svg", "image/svg+xml"},
    {".png", "image/png"},
    {".jpg", "image/jpeg"},
    {".ico", "image/x-icon"},
    {".json", "application/json"},
    {".map", "application/json"},
    {".woff2", "font/woff2"},
    {".woff", "font/woff"},
    {".txt", "text/plain; charset=utf-8"},
    {".csv", "text/csv; charset=utf-8"},
    {".wasm", "application/wasm"},
    {".webmanifest", "application/manifest+json"},
}};

bool ends_with_ci(std::string_view text, std::string_view suffix) {
  if (text.size() < suffix.size()) return false;
  const auto tail = text.substr(text.size() - suffix.size());
  for (std::size_t i = 0; i < suffix.size(); ++i) {
    char c = tail[i];
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
    if (c != suffix[i]) return false;
  }
  return true;
}

Response not_found() {
  return text_response(http::status::not_found, "Not Found\n");
}

std::optional<std::string> read_file(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) return std::nullopt;
  std::string data{std::istreambuf_iterator<char>{in}, std::istreambuf_iterator<char>{}};
  if (in.bad()) return std::nullopt;
  return data;
}

}  // namespace

std::string_view content_type_for(std::string_view filename) {
  for (const auto& entry : kTypes) {
    if (ends_with_ci(filename, entry.extension)) return entry.type;
  }
  return "application/octet-stream";
}

StaticFiles::StaticFiles(std::filesystem::path web_root) : root_(std::move(web_root)) {}

Response StaticFiles::serve(const Request& request) const {
  if (request.method() != http::verb::get && request.method() != http::verb::head) {
    auto res = error_response(http::status::method_not_allowed, "method_not_allowed",
                              "only GET and HEAD are allowed for static files");
    res.set(http::field::allow, "GET, HEAD");
    return res;
  }
  if (root_.empty()) return not_found();

  const auto raw_path = split_target(request.target()).first;
  const auto decoded = percent_decode(raw_path);
  if (!decoded || decoded->empty() || decoded->front() != '/') {
    return text_response(http::status::bad_request, "Bad Request\n");
  }
  std::filesystem::path relative;
  std::string_view rest = std::string_view{*decoded}.substr(1);
  while (!rest.empty()) {
    const auto slash = rest.find('/');
    const std::string_view segment = rest.substr(0, slash);
    rest = slash == std::string_view::npos ? std::string_view{} : rest.substr(slash + 1);
    if (segment.empty()) continue;
    if (segment == "." || segment == ".." ||
        segment.find_first_of(std::string_view{"\\\0:", 3}) != std::string_view::npos) {
      return text_response(http::status::bad_request, "Bad Request\n");
    }
    relative /= std::string{segment};
  }

  std::filesystem::path file = root_ / relative;
  std::error_code ec;
  if (std::filesystem::is_directory(file, ec)) file /= "index.html";
  if (!std::filesystem::is_regular_file(file, ec)) return not_found();
  auto data = read_file(file);
  if (!data) return not_found();

  const auto name = file.filename().string();
  const auto type = content_type_for(name);
  Response res = text_response(http::status::ok, *std::move(data), type);
  res.set("X-Content-Type-Options", "nosniff");
  if (ends_with_ci(name, ".html") || ends_with_ci(name, ".htm")) {
    res.set(http::field::cache_control, "no-cache");
  }
  return res;
}

}  // namespace bead::server
