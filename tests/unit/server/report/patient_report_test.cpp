#include "server/report/patient_report.hpp"

#include <gtest/gtest.h>

namespace bead::server {
namespace {

using nlohmann::json;

std::size_t occurrences(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto p = text.find(what); p != std::string::npos; p = text.find(what, p + 1)) ++n;
  return n;
}

json patient() {
  return {{"id", 4},
          {"display_name", "B & <i>C</i>"},
          {"birth_year", 1950},
          {"affected_side", "left"},
          {"notes", ""},
          {"created_at", "2026-01-01T00:00:00Z"}};
}

TEST(PatientReport, ChartsEachKeyMetricOverTheSessions) {
  const json sessions = json::array({{{"id", 2}, {"trials_completed", 8}, {"trials_total", 8}},
                                     {{"id", 1}, {"trials_completed", 6}, {"trials_total", 8}}});
  const json progress = {
      {"patient_id", 4},
      {"sessions", json::array({{{"session_id", 1},
                                 {"created_at", "2026-01-02T10:00:00Z"},
                                 {"state", "stopped"},
                                 {"trials", 3},
                                 {"medians", {{"movement_time_s", 1.6}, {"sparc", -2.1}}}},
                                {{"session_id", 2},
                                 {"created_at", "2026-01-09T10:00:00Z"},
                                 {"state", "completed"},
                                 {"trials", 4},
                                 {"medians", {{"movement_time_s", 1.3}, {"sparc", -1.7}}}}})}};
  const std::string html = patient_report_html(patient(), sessions, progress);
  EXPECT_NE(html.find("B &amp; &lt;i&gt;C&lt;/i&gt;"), std::string::npos);
  EXPECT_EQ(html.find("<i>"), std::string::npos);
  EXPECT_EQ(occurrences(html, "<svg"), 2u) << "one chart per metric with data";
  EXPECT_NE(html.find("Movement time"), std::string::npos);
  EXPECT_NE(html.find("Smoothness (SPARC)"), std::string::npos);
  EXPECT_EQ(occurrences(html, "<circle"), 4u) << "one point per session and metric";
  EXPECT_NE(html.find("6 of 8"), std::string::npos) << "session 1's trials";
  EXPECT_LT(html.find("2026-01-02"), html.find("2026-01-09")) << "oldest session first";
}

TEST(PatientReport, WithoutSessionsSaysSo) {
  const std::string html =
      patient_report_html(patient(), json::array(), {{"sessions", json::array()}});
  EXPECT_NE(html.find("No sessions yet."), std::string::npos);
  EXPECT_EQ(html.find("<svg"), std::string::npos);
}

}  // namespace
}  // namespace bead::server
