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
  const std::string html = patient_report_html(patient(), sessions, progress, json::object());
  EXPECT_NE(html.find("B &amp; &lt;i&gt;C&lt;/i&gt;"), std::string::npos);
  EXPECT_EQ(html.find("<i>"), std::string::npos);
  EXPECT_EQ(occurrences(html, "<svg"), 2u) << "one chart per metric with data";
  EXPECT_NE(html.find("Movement time"), std::string::npos);
  EXPECT_NE(html.find("Smoothness (SPARC)"), std::string::npos);
  EXPECT_EQ(occurrences(html, "<circle"), 4u) << "one point per session and metric";
  EXPECT_NE(html.find("6 of 8"), std::string::npos) << "session 1's trials";
  EXPECT_LT(html.find("2026-01-02"), html.find("2026-01-09")) << "oldest session first";
}

TEST(PatientReport, TheRecordScoresAndEachModesLineByDate) {
  json p = patient();
  p["diagnosis"] = "Ischaemic stroke";
  p["onset_date"] = "2025-11-03";
  p["dominant_hand"] = "right";
  const json scores = {
      {"scales",
       {{{"id", "fm_ue"}, {"abbreviation", "FMA-UE"}, {"unit", "points"}, {"maximum", 66}},
        {{"id", "mas"},
         {"abbreviation", "MAS"},
         {"unit", ""},
         {"maximum", 4},
         {"parts", {{{"id", "elbow_flexors"}, {"label", "Elbow flexors"}}}}}}},
      {"scores",
       {{{"scale", "fm_ue"}, {"assessed_on", "2026-01-05"}, {"score", 31}, {"notes", ""}},
        {{"scale", "mas"},
         {"assessed_on", "2026-01-05"},
         {"part", "elbow_flexors"},
         {"score", 1.5},
         {"grade", "1+"},
         {"notes", ""}}}}};
  const json sessions = json::array({{{"id", 1},
                                      {"trials_completed", 8},
                                      {"trials_total", 8},
                                      {"created_by_username", "ann"},
                                      {"active_s", 125.0},
                                      {"reaches_done", 4},
                                      {"reaches_reached", 3}}});
  const json progress = {
      {"sessions", json::array({{{"session_id", 1},
                                 {"date", "2026-01-02T10:00:00Z"},
                                 {"state", "aborted"},
                                 {"ended_early", true},
                                 {"modes",
                                  {{"active", {{"medians", {{"movement_time_s", 1.6}}}}},
                                   {"passive", {{"medians", {{"movement_time_s", 1.5}}}}}}}}})}};
  const std::string html = patient_report_html(p, sessions, progress, scores);
  for (const char* shown :
       {"Ischaemic stroke", "2025-11-03", "right", "31 / 66 points", "MAS, Elbow flexors", "1+",
        "ann", "2:05", "3 of 4", "aborted (ended early)", "days since the first session",
        "passive (the robot"}) {
    EXPECT_NE(html.find(shown), std::string::npos) << shown;
  }
  EXPECT_EQ(occurrences(html, "<circle"), 2u) << "one point per mode";
}

TEST(PatientReport, WithoutSessionsSaysSo) {
  const std::string html =
      patient_report_html(patient(), json::array(), {{"sessions", json::array()}}, json::object());
  EXPECT_NE(html.find("No sessions yet."), std::string::npos);
  EXPECT_EQ(html.find("<svg"), std::string::npos);
}

}  // namespace
}  // namespace bead::server
