// Serves the dashboard's files from a web root directory.
//
// Only the dashboard's own files: index.html, patient.html (also at /patient) and the files under
// css/, js/ and vendor/ (kServedEntries in static_files.cpp, the one list), never what else lives
// in web/ (node_modules/, package.json, package-lock.json, README.md, tools/) nor a dot file. A
// symbolic link is followed only to a file inside the web root (by its canonical path); a
// symbolically linked directory is not entered.
//
// The files are read into memory when StaticFiles is made (at server start: the dashboard is
// ~2.5 MB), so serving never touches the disk on an io thread; a change to the web root shows
// after a restart (tests make a new StaticFiles).
#pragma once

#include <cstddef>
#include <filesystem>
#include <map>
#include <string>
#include <string_view>

#include "server/http/http_types.hpp"

namespace bead::server {

// The Content-Type for a file name by its extension (.html .js .mjs .css .svg .png .json
// .map .woff2 .ico .txt .csv .wasm ...); application/octet-stream when unknown.
std::string_view content_type_for(std::string_view filename);

class StaticFiles {
 public:
  // Reads the served files of `web_root`; one that cannot be read, a symbolic link out of the
  // root, and files beyond 64 MiB in all are left out with a warn line in the log
  // (event=static_file_skipped). An empty web_root serves nothing (every request is a 404).
  explicit StaticFiles(std::filesystem::path web_root);

  // Answers a GET or HEAD for the request's path: "/" and directories map to index.html.
  // A path with a ".." or "." segment, a backslash or NUL (also percent-encoded), or a
  // malformed escape is a 400; a file not served a plain-text 404; another method a 405 JSON
  // error. HTML is sent with Cache-Control: no-cache and the Content-Security-Policy of its
  // inline scripts (server/http/security_headers.hpp page_policy). The body is always the file (the
  // session strips it for HEAD). Thread-safe (nothing changes after construction).
  Response serve(const Request& request) const;

  // How many files are served.
  std::size_t size() const { return files_.size(); }

 private:
  struct File {
    std::string body;
    std::string_view type;
    std::string policy;  // HTML only
  };
  void load_tree(const std::filesystem::path& root, const std::filesystem::path& entry);
  void load_file(const std::filesystem::path& root, const std::filesystem::path& file);

  std::map<std::string, File, std::less<>> files_;  // by path relative to the root ("js/app.js")
  std::size_t bytes_ = 0;
};

}  // namespace bead::server
