#include "server/http/log.hpp"

#include <array>
#include <ctime>
#include <mutex>

namespace bead::server {

namespace {

std::mutex log_mutex;
std::FILE* log_stream = nullptr;  // stdout when null

std::string_view level_name(LogLevel level) {
  switch (level) {
    case LogLevel::debug:
      return "debug";
    case LogLevel::info:
      return "info";
    case LogLevel::warn:
      return "warn";
    case LogLevel::error:
      return "error";
  }
  return "info";
}

std::string utc_millis(std::chrono::system_clock::time_point time) {
  const auto ms =
      std::chrono::duration_cast<std::chrono::milliseconds>(time.time_since_epoch()).count();
  const std::time_t seconds = static_cast<std::time_t>(ms / 1000);
  std::tm tm{};
  gmtime_r(&seconds, &tm);
  std::array<char, 40> text{};
  const auto n = std::snprintf(text.data(), text.size(), "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ",
                               tm.tm_year + 1900, tm.tm_mon + 1, tm.tm_mday, tm.tm_hour, tm.tm_min,
                               tm.tm_sec, static_cast<int>(ms % 1000));
  return std::string(text.data(), static_cast<std::size_t>(n));
}

bool bare(std::string_view value) {
  if (value.empty()) return false;
  for (const char c : value) {
    const auto u = static_cast<unsigned char>(c);
    if (u <= ' ' || u == 0x7f || c == '=' || c == '"' || c == '\\') return false;
  }
  return true;
}

}  // namespace

std::string logfmt_value(std::string_view value) {
  if (bare(value)) return std::string(value);
  std::string out = "\"";
  for (const char c : value) {
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\r':
        out += "\\r";
        break;
      case '\t':
        out += "\\t";
        break;
      default:
        if (static_cast<unsigned char>(c) < ' ' || c == 0x7f) {
          std::array<char, 8> hex{};
          std::snprintf(hex.data(), hex.size(), "\\x%02x", static_cast<unsigned char>(c));
          out += hex.data();
        } else {
          out += c;
        }
    }
  }
  out += '"';
  return out;
}

std::string logfmt_line(std::chrono::system_clock::time_point time, LogLevel level,
                        std::string_view event, std::initializer_list<LogField> fields) {
  std::string line = "time=" + utc_millis(time);
  line += " level=";
  line += level_name(level);
  line += " event=";
  line += logfmt_value(event);
  for (const auto& field : fields) {
    line += ' ';
    line += field.key;
    line += '=';
    line += logfmt_value(field.value);
  }
  return line;
}

void log_event(LogLevel level, std::string_view event, std::initializer_list<LogField> fields) {
  try {
    std::string line = logfmt_line(std::chrono::system_clock::now(), level, event, fields);
    line += '\n';
    std::lock_guard lock(log_mutex);
    std::FILE* out = log_stream != nullptr ? log_stream : stdout;
    std::fwrite(line.data(), 1, line.size(), out);
    std::fflush(out);
  } catch (...) {
    // Out of memory: nothing sensible left to do.
  }
}

void set_log_stream(std::FILE* stream) {
  std::lock_guard lock(log_mutex);
  log_stream = stream;
}

}  // namespace bead::server
