#include "server/report/pdf_renderer.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>
#include <vector>

extern char** environ;

namespace bead::server {
namespace {

namespace fs = std::filesystem;
using engine::Error;

// A directory under the system's temporary one, removed with this object.
class TempDir {
 public:
  TempDir() {
    std::error_code ec;
    fs::path base = fs::temp_directory_path(ec);
    if (ec) base = "/tmp";
    std::string pattern = (base / "bead-pdf-XXXXXX").string();
    if (::mkdtemp(pattern.data()) != nullptr) path_ = pattern;
  }
  ~TempDir() {
    std::error_code ec;
    if (!path_.empty()) fs::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

std::string read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream out;
  out << in.rdbuf();
  return out.str();
}

// The last line of the browser's log that says something, for the error message.
std::string last_log_line(const fs::path& log) {
  std::istringstream in(read_file(log));
  std::string line, last;
  while (std::getline(in, line))
    if (!line.empty() && line.find("dbus") == std::string::npos) last = line;
  return last.size() > 300 ? last.substr(0, 300) : last;
}

}  // namespace

engine::Result<std::string> html_to_pdf(const std::string& html, const PdfConfig& config) {
  TempDir dir;
  if (dir.path().empty())
    return Error{engine::ErrorCode::pdf_failed, "cannot create a temporary directory for the PDF",
                 ""};
  const fs::path page = dir.path() / "report.html";
  const fs::path pdf = dir.path() / "report.pdf";
  const fs::path log = dir.path() / "chromium.log";
  {
    std::ofstream out(page, std::ios::binary);
    out << html;
    if (!out)
      return Error{engine::ErrorCode::pdf_failed, "cannot write the report for the PDF", ""};
  }
  std::vector<std::string> args = {
      config.chromium,          "--headless",
      "--disable-gpu",          "--no-sandbox",
      "--no-first-run",         "--no-default-browser-check",
      "--disable-extensions",   "--user-data-dir=" + (dir.path() / "profile").string(),
      "--no-pdf-header-footer", "--print-to-pdf=" + pdf.string(),
      "file://" + page.string()};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);

  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log.c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0600);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  // Not the server's sockets (Asio opens them without CLOEXEC): a browser outliving a crashed
  // server must not keep its port.
  posix_spawn_file_actions_addclosefrom_np(&actions, STDERR_FILENO + 1);
  posix_spawnattr_t attributes;
  posix_spawnattr_init(&attributes);
  // Its own process group, so a timeout kills the browser's helper processes too.
  posix_spawnattr_setflags(&attributes, POSIX_SPAWN_SETPGROUP);
  posix_spawnattr_setpgroup(&attributes, 0);
  pid_t pid = 0;
  const int spawned =
      posix_spawnp(&pid, config.chromium.c_str(), &actions, &attributes, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  posix_spawnattr_destroy(&attributes);
  if (spawned != 0)
    return Error{engine::ErrorCode::pdf_unavailable,
                 "cannot start " + config.chromium + " to render the PDF (" +
                     std::strerror(spawned) + "); scripts/setup installs Debian's chromium",
                 ""};

  const auto deadline = std::chrono::steady_clock::now() + config.timeout;
  int status = 0;
  for (;;) {
    const pid_t done = ::waitpid(pid, &status, WNOHANG);
    if (done == pid) break;
    if (done < 0 && errno != EINTR) {
      ::kill(-pid, SIGKILL);
      return Error{engine::ErrorCode::pdf_failed, "lost the chromium process", ""};
    }
    if (std::chrono::steady_clock::now() > deadline) {
      ::kill(-pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      return Error{
          engine::ErrorCode::pdf_failed,
          "chromium did not finish the PDF within " + std::to_string(config.timeout.count()) + " s",
          ""};
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ::kill(-pid, SIGKILL);  // helpers left behind, if any
  std::string bytes = read_file(pdf);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0 || bytes.rfind("%PDF", 0) != 0)
    return Error{engine::ErrorCode::pdf_failed,
                 "chromium did not write the PDF: " + last_log_line(log), ""};
  return bytes;
}

}  // namespace bead::server
