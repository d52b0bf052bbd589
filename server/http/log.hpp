// The structured log of `bead serve`: one line per event in logfmt, on stdout, e.g.
//   time=2026-12-17T18:00:00.123Z level=info event=listening url=http://127.0.0.1:8080 msg="…"
// `time` is UTC with milliseconds, `level` one of debug, info, warn, error, `event` a fixed name
// (docs/api.md "Log"), then the event's own fields. A value is written bare when it is a
// non-empty run of printable characters without space, '=', '"' or a backslash; otherwise it is
// quoted, with the quote, the backslash, newline, return and tab escaped as in C. Lines are
// written whole (one write under a mutex, then flushed), so the lines of different threads never
// interleave. Never called on the control tick.
#pragma once

#include <chrono>
#include <cstdio>
#include <initializer_list>
#include <string>
#include <string_view>

namespace bead::server {

enum class LogLevel { debug, info, warn, error };

struct LogField {
  std::string_view key;
  std::string value;
};

// One line without its line end.
std::string logfmt_line(std::chrono::system_clock::time_point time, LogLevel level,
                        std::string_view event, std::initializer_list<LogField> fields);
// A value as logfmt writes it (bare or quoted).
std::string logfmt_value(std::string_view value);

void log_event(LogLevel level, std::string_view event, std::initializer_list<LogField> fields = {});

// Where the lines go: stdout unless set (tests). Not thread-safe with log_event; set it first.
void set_log_stream(std::FILE* stream);

}  // namespace bead::server
