#pragma once

// Helpers shared by the db unit tests: a temporary directory removed at the end, file bytes,
// unwritable files and directories, and deterministic samples.

#include <fcntl.h>
#include <linux/fs.h>
#include <stdlib.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "engine/therapy/sample.hpp"

namespace bead::db::testing {

class TempDir {
 public:
  TempDir() {
    std::string pattern = (std::filesystem::temp_directory_path() / "bead_db_test_XXXXXX").string();
    char* made = mkdtemp(pattern.data());
    path_ = made != nullptr ? std::filesystem::path(made) : std::filesystem::path();
  }
  ~TempDir() {
    std::error_code ignored;
    std::filesystem::permissions(path_, std::filesystem::perms::owner_all,
                                 std::filesystem::perm_options::add, ignored);
    std::filesystem::remove_all(path_, ignored);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  const std::filesystem::path& path() const { return path_; }
  std::string file(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

inline std::vector<char> file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<char>(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

inline void write_file(const std::string& path, const std::string& content) {
  std::ofstream out(path, std::ios::binary);
  out << content;
}

// Makes a file or directory unwritable (`on`) or writable again: chmod for ordinary users, the
// immutable attribute for root (who ignores permission bits). False when neither works here.
inline bool make_unwritable(const std::string& path, bool on) {
  namespace fs = std::filesystem;
  if (geteuid() != 0) {
    using fs::perms;
    const bool dir = fs::is_directory(path);
    const perms readable = dir ? perms::owner_read | perms::owner_exec : perms::owner_read;
    fs::permissions(path, on ? readable : readable | perms::owner_write);
    return true;
  }
  const int fd = ::open(path.c_str(), O_RDONLY);
  if (fd < 0) return false;
  int flags = 0;
  bool ok = ioctl(fd, FS_IOC_GETFLAGS, &flags) == 0;
  if (ok) {
    flags = on ? (flags | FS_IMMUTABLE_FL) : (flags & ~FS_IMMUTABLE_FL);
    ok = ioctl(fd, FS_IOC_SETFLAGS, &flags) == 0;
  }
  ::close(fd);
  return ok;
}

// Sample k of a 1 kHz recording: every field differs from sample to sample.
inline engine::Sample make_sample(std::int64_t k) {
  const double t = static_cast<double>(k) * 1e-3;
  engine::Sample s;
  s.t_s = t;
  s.hand_position = {0.1 * std::sin(t), 0.05 * std::cos(t), 0.01 * t};
  s.hand_velocity = {0.1 * std::cos(t), -0.05 * std::sin(t), 0.01};
  s.interaction_force = {1.0 + t, -2.0 * t, 0.5 / (1.0 + t)};
  s.bead_position = {0.1 * std::sin(t + 0.01), 0.05 * std::cos(t + 0.01), 0.0125 * t};
  s.command_force = {-3.0 * t, 4.5, 1e-9 * static_cast<double>(k)};
  s.trial_index = static_cast<std::int32_t>(k / 1500) - 1;
  s.state = (k / 3000) % 2 == 0 ? engine::SessionState::running : engine::SessionState::paused;
  s.safety_flags = static_cast<std::uint8_t>(k % 7);
  return s;
}

inline bool same_sample(const engine::Sample& a, const engine::Sample& b) {
  return a.t_s == b.t_s && a.hand_position == b.hand_position &&
         a.hand_velocity == b.hand_velocity && a.interaction_force == b.interaction_force &&
         a.bead_position == b.bead_position && a.command_force == b.command_force &&
         a.trial_index == b.trial_index && a.state == b.state && a.safety_flags == b.safety_flags;
}

}  // namespace bead::db::testing
