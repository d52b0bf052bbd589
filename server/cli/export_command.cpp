#include "server/cli/export_command.hpp"

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "server/json/device_config_json.hpp"
#include "server/report/session_export.hpp"

namespace bead::server {
namespace {

int fail(const std::string& message) {
  std::cerr << "bead export: " << message << "\n";
  return 2;
}

// Writes every piece of `stream` to `out`; an error message, or "" when complete.
std::string copy_stream(BodyStream& stream, std::ostream& out) {
  std::string piece;
  for (;;) {
    piece.clear();
    auto more = stream.next(piece);
    if (!more) return more.error().message;
    out.write(piece.data(), static_cast<std::streamsize>(piece.size()));
    if (!out) return "cannot write the output";
    if (!*more) return "";
  }
}

}  // namespace

int run_export(const ExportOptions& options) {
  engine::SessionConfig device;
  if (auto read = read_device_config(options.device_path, device); !read)
    return fail(read.error().message);
  std::optional<std::string_view> table;
  if (options.table) table = *options.table;
  auto request = parse_export_request(options.session_id, options.format, table);
  if (!request) return fail("--" + request.error().field + ": " + request.error().message);
  auto stream = open_session_export(options.db_path, *request, device.robot, true);
  if (!stream) {
    const auto& e = stream.error();
    if (e.code == engine::ErrorCode::not_found)
      return fail("--session: no session " + std::to_string(options.session_id));
    return fail("cannot export from " + options.db_path + ": " + e.message);
  }
  if (options.out_path == "-") {
    std::ios::sync_with_stdio(false);
    const std::string error = copy_stream(**stream, std::cout);
    std::cout.flush();
    return error.empty() ? 0 : fail(error);
  }
  const std::filesystem::path out(options.out_path);
  const std::filesystem::path partial = out.string() + ".partial-" + std::to_string(::getpid());
  std::string error;
  {
    std::ofstream file(partial, std::ios::binary | std::ios::trunc);
    if (!file) return fail("--out: cannot write " + partial.string());
    error = copy_stream(**stream, file);
    file.close();
    if (error.empty() && !file) error = "cannot write " + partial.string();
  }
  std::error_code ec;
  if (error.empty()) std::filesystem::rename(partial, out, ec);
  if (!error.empty() || ec) {
    std::filesystem::remove(partial, ec);
    return fail(error.empty() ? "--out: cannot rename to " + out.string() : error);
  }
  return 0;
}

Command add_export_command(CLI::App& bead) {
  return make_command<ExportOptions>(
      bead, "export",
      "Write a stored session as JSON (everything) or CSV (one table), as the API does",
      [](CLI::App& app, ExportOptions& o) {
        app.add_option("--db", o.db_path, "SQLite database file")->capture_default_str();
        app.add_option("--session", o.session_id, "Session id")->required();
        app.add_option("--format", o.format, "json or csv")->capture_default_str();
        app.add_option("--table", o.table, "CSV: telemetry, trials or events");
        app.add_option("--out", o.out_path, "Output file ('-': stdout)")->capture_default_str();
        app.add_option("--device", o.device_path,
                       "Device JSON file the server runs with (docs/api.md \"Device\")");
      },
      run_export);
}

}  // namespace bead::server
