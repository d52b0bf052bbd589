#include "server/http/static_files.hpp"

#include <algorithm>
#include <array>
#include <fstream>
#include <iterator>
#include <optional>
#include <system_error>
#include <utility>

#include "server/http/log.hpp"
#include "server/http/security_headers.hpp"

namespace bead::server {

namespace fs = std::filesystem;

namespace {

// The dashboard's own files, relative to the web root: a file, or a directory served with
// everything under it. The rest of web/ (node_modules/, package*.json, README.md, tools/) is
// for building and testing the dashboard, not for browsers. patient.html is the patient's
// screen, served at /patient.
constexpr std::array<std::string_view, 5> kServedEntries{"index.html", "patient.html", "css", "js",
                                                         "vendor"};

constexpr std::uintmax_t kMaxBytes = 64 * 1024 * 1024;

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

std::optional<std::string> read_file(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) return std::nullopt;
  std::string data{std::istreambuf_iterator<char>{in}, std::istreambuf_iterator<char>{}};
  if (in.bad()) return std::nullopt;
  return data;
}

void skipped(const fs::path& path, const std::string& why) {
  log_event(LogLevel::warn, "static_file_skipped",
            {{"path", path.string()}, {"msg", "not served: " + why}});
}

// Whether a path relative to the web root names a served file: it starts with one of
// kServedEntries and no part of it is a dot file (nor "..").
bool is_served(const fs::path& relative) {
  if (relative.empty()) return false;
  const std::string first = relative.begin()->string();
  if (std::find(kServedEntries.begin(), kServedEntries.end(), first) == kServedEntries.end())
    return false;
  return std::none_of(relative.begin(), relative.end(), [](const fs::path& part) {
    const std::string name = part.string();
    return name.empty() || name.front() == '.';
  });
}

bool is_dot_file(const fs::path& path) {
  const std::string name = path.filename().string();
  return !name.empty() && name.front() == '.';
}

}  // namespace

std::string_view content_type_for(std::string_view filename) {
  for (const auto& entry : kTypes) {
    if (ends_with_ci(filename, entry.extension)) return entry.type;
  }
  return "application/octet-stream";
}

StaticFiles::StaticFiles(fs::path web_root) {
  if (web_root.empty()) return;
  std::error_code ec;
  const fs::path root = fs::canonical(web_root, ec);
  if (ec) {
    skipped(web_root, "the web root cannot be resolved: " + ec.message());
    return;
  }
  for (const auto entry : kServedEntries) load_tree(root, root / entry);
}

void StaticFiles::load_tree(const fs::path& root, const fs::path& entry) {
  std::error_code ec;
  const auto status = fs::symlink_status(entry, ec);
  if (ec || !fs::exists(status)) return;
  if (fs::is_symlink(status) && fs::is_directory(entry, ec))
    return skipped(entry, "a symbolic link to a directory");
  if (!fs::is_directory(status)) return load_file(root, entry);
  // Not following directory links: they are reported, never entered.
  fs::recursive_directory_iterator it{entry, fs::directory_options::none, ec};
  for (; !ec && it != fs::recursive_directory_iterator{}; it.increment(ec)) {
    const fs::path& path = it->path();
    std::error_code type_ec;
    if (is_dot_file(path)) {
      if (it->is_directory(type_ec) && !it->is_symlink(type_ec)) it.disable_recursion_pending();
      continue;
    }
    if (it->is_symlink(type_ec) && it->is_directory(type_ec)) {
      skipped(path, "a symbolic link to a directory");
    } else if (!it->is_directory(type_ec)) {
      load_file(root, path);
    }
  }
  if (ec) skipped(entry, "cannot list it: " + ec.message());
}

void StaticFiles::load_file(const fs::path& root, const fs::path& file) {
  std::error_code ec;
  const fs::path real = fs::canonical(file, ec);
  if (ec) return skipped(file, ec.message());
  // The file itself, or the target of a link: either way one that is served by its own name.
  if (!is_served(real.lexically_relative(root)))
    return skipped(file, "a symbolic link to " + real.string() + ", which is not served");
  if (!fs::is_regular_file(real, ec)) return skipped(file, "not a regular file");
  const auto size = fs::file_size(real, ec);
  if (ec) return skipped(file, ec.message());
  if (bytes_ + size > kMaxBytes) return skipped(file, "the served files would exceed 64 MiB");
  auto data = read_file(real);
  if (!data) return skipped(file, "cannot be read");
  bytes_ += data->size();
  const std::string name = file.filename().string();
  File entry{*std::move(data), content_type_for(name), {}};
  if (entry.type.starts_with("text/html")) entry.policy = page_policy(entry.body);
  files_.insert_or_assign(file.lexically_relative(root).generic_string(), std::move(entry));
}

Response StaticFiles::serve(const Request& request) const {
  if (request.method() != http::verb::get && request.method() != http::verb::head) {
    auto res =
        error_response(http::status::method_not_allowed, engine::ErrorCode::method_not_allowed,
                       "only GET and HEAD are allowed for static files");
    res.set(http::field::allow, "GET, HEAD");
    return res;
  }

  const auto raw_path = split_target(request.target()).first;
  const auto decoded = percent_decode(raw_path);
  if (!decoded || decoded->empty() || decoded->front() != '/') {
    return text_response(http::status::bad_request, "Bad Request\n");
  }
  std::string key;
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
    if (!key.empty()) key += '/';
    key += segment;
  }

  auto file = files_.find(key.empty() ? "index.html" : key);
  if (file == files_.end() && !key.empty()) file = files_.find(key + "/index.html");
  if (file == files_.end() && key == "patient") file = files_.find("patient.html");
  if (file == files_.end()) return not_found();

  Response res = text_response(http::status::ok, file->second.body, file->second.type);
  if (!file->second.policy.empty()) {
    res.set(http::field::cache_control, "no-cache");
    res.set("Content-Security-Policy", file->second.policy);
  }
  return res;
}

}  // namespace bead::server
