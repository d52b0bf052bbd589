#include "server/http/log.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <string>

namespace bead::server {
namespace {

TEST(Log, ALineIsLogfmtWithUtcMillisecondsLevelEventAndFields) {
  // 2026-12-17T18:00:00.123Z
  const auto t = std::chrono::system_clock::time_point(std::chrono::milliseconds(1797530400123));
  EXPECT_EQ(logfmt_line(t, LogLevel::info, "listening",
                        {{"address", "127.0.0.1:8080"}, {"msg", "listening on http://x"}}),
            "time=2026-12-17T18:00:00.123Z level=info event=listening address=127.0.0.1:8080 "
            "msg=\"listening on http://x\"");
  EXPECT_EQ(logfmt_line(t, LogLevel::error, "error", {}),
            "time=2026-12-17T18:00:00.123Z level=error event=error");
}

TEST(Log, ValuesAreQuotedAndEscapedWhenTheyMustBe) {
  EXPECT_EQ(logfmt_value("plain/path:1"), "plain/path:1");
  EXPECT_EQ(logfmt_value(""), "\"\"");
  EXPECT_EQ(logfmt_value("a b"), "\"a b\"");
  EXPECT_EQ(logfmt_value("k=v"), "\"k=v\"");
  EXPECT_EQ(logfmt_value("say \"hi\"\\"), "\"say \\\"hi\\\"\\\\\"");
  EXPECT_EQ(logfmt_value("two\nlines\r\t"), "\"two\\nlines\\r\\t\"");
  EXPECT_EQ(logfmt_value(std::string("\x01", 1)), "\"\\x01\"");
}

TEST(Log, EventsAreWrittenAsWholeLinesToTheStream) {
  std::FILE* f = std::tmpfile();
  ASSERT_NE(f, nullptr);
  set_log_stream(f);
  log_event(LogLevel::warn, "sessions_interrupted", {{"count", "2"}});
  set_log_stream(nullptr);
  std::rewind(f);
  char buffer[256] = {};
  ASSERT_NE(std::fgets(buffer, sizeof buffer, f), nullptr);
  std::fclose(f);
  const std::string line(buffer);
  EXPECT_EQ(line.substr(0, 5), "time=");
  EXPECT_NE(line.find("Z level=warn event=sessions_interrupted count=2\n"), std::string::npos)
      << line;
}

}  // namespace
}  // namespace bead::server
