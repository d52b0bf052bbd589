// Serves the dashboard's files from a web root directory.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

#include "server/http_types.hpp"

namespace bead::server {

// The Content-Type for a file name by its extension (.html .js .mjs .css .svg .png .json
// .map .woff2 .ico .txt .csv .wasm ...); application/octet-stream when unknown.
std::string_view content_type_for(std::string_view filename);

class StaticFiles {
 public:
  // An empty web_root serves nothing (every request is a 404).
  explicit StaticFiles(std::filesystem::path web_root);

  // Answers a GET or HEAD for the request's path: "/" and directories map to index.html.
  // A path with a ".." or "." segment, a backslash or NUL (also percent-encoded), or a
  // malformed escape is a 400; a missing file a plain-text 404; another method a 405 JSON
  // error. HTML is sent with Cache-Control: no-cache. The body is always the file (the
  // session strips it for HEAD). Thread-safe.
  Response serve(const Request& request) const;

 private:
  std::filesystem::path root_;
};

}  // namespace bead::server
