#include "server/report/session_report.hpp"

#include <gtest/gtest.h>

#include "tests/unit/server/stored_session.hpp"

namespace bead::server {
namespace {

std::size_t occurrences(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto p = text.find(what); p != std::string::npos; p = text.find(what, p + 1)) ++n;
  return n;
}

// The first page is the summary a clinician reads in a minute; it ends with a signature line.
TEST(SessionReport, OpensWithASummaryAndEndsWithASignatureLine) {
  const testing::StoredSession s;
  auto html = render_session_report(s.db_path, s.session_id, engine::RobotConfig{});
  ASSERT_TRUE(html.ok()) << html.error().message;
  const auto summary = html->find("<h2>Summary</h2>");
  ASSERT_NE(summary, std::string::npos);
  EXPECT_LT(summary, html->find("<h2>Plan</h2>"));
  for (const char* fact : {"<dt>Patient</dt>", "<dt>Date</dt>", "<dt>Reaches</dt>",
                           "<dt>Assistance</dt>", "<dt>Typical reach</dt>"})
    EXPECT_NE(html->find(fact, summary), std::string::npos) << fact;
  EXPECT_NE(html->find("cm/s"), std::string::npos) << "speeds in cm/s";
  EXPECT_EQ(html->find("(UTC)"), std::string::npos) << "times in the local zone, not UTC";
  const auto signature = html->find("<h2>Reviewed by</h2>");
  ASSERT_NE(signature, std::string::npos);
  EXPECT_NE(html->find("Signature:", signature), std::string::npos);
}

TEST(SessionReport, HasThePlanTrialsPlotsAndSafetyEvents) {
  const testing::StoredSession s;
  auto html = render_session_report(s.db_path, s.session_id, engine::RobotConfig{});
  ASSERT_TRUE(html.ok()) << html.error().message;
  EXPECT_EQ(html->rfind("<!DOCTYPE html>", 0), 0u);
  for (const char* section : {"<h2>Plan</h2>", "<h2>Trials</h2>", "<h2>Path and speed</h2>",
                              "<h2>Safety events</h2>", "<h2>State changes</h2>"})
    EXPECT_NE(html->find(section), std::string::npos) << section;
  EXPECT_EQ(occurrences(*html, "<svg"), 3u) << "top view, side view, speed";
  EXPECT_NE(html->find("force_clamped"), std::string::npos);
  EXPECT_NE(html->find("120.500"), std::string::npos) << "the clamped force's value";
  EXPECT_NE(html->find("2500 samples recorded"), std::string::npos);
  EXPECT_NE(html->find("Point to point"), std::string::npos) << "the plan's exercise, by its label";
  EXPECT_EQ(html->find("point_to_point"), std::string::npos) << "no raw names";
  EXPECT_EQ(html->find("<pre>"), std::string::npos) << "no raw JSON";
  // The planned paths (dashed) are drawn beside the hand's.
  EXPECT_GE(occurrences(*html, "stroke-dasharray"), 2u);
  EXPECT_EQ(html->find("<script"), std::string::npos);
}

TEST(SessionReport, EscapesWhatUsersTyped) {
  const testing::StoredSession s(10, "<script>alert(1)</script>");
  auto html = render_session_report(s.db_path, s.session_id, engine::RobotConfig{});
  ASSERT_TRUE(html.ok());
  EXPECT_EQ(html->find("<script"), std::string::npos);
  EXPECT_NE(html->find("&lt;script&gt;alert(1)&lt;/script&gt;"), std::string::npos);
  EXPECT_EQ(html->find("&amp;lt;"), std::string::npos) << "escaped once, the title too";
  // The trial's error message, quotes and all.
  EXPECT_NE(html->find("no movement found, &quot;x&quot;"), std::string::npos);
}

TEST(SessionReport, UnknownSessionIsNotFound) {
  const testing::StoredSession s(10);
  auto html = render_session_report(s.db_path, s.session_id + 5, engine::RobotConfig{});
  ASSERT_FALSE(html.ok());
  EXPECT_EQ(html.error().code, "not_found");
}

TEST(SessionReport, DigestKeepsAboutTheAskedNumberOfPoints) {
  const testing::StoredSession s(10'000);
  auto store = db::Store::open(s.db_path);
  ASSERT_TRUE(store.ok());
  auto digest = digest_telemetry(*store, s.session_id, 1000);
  ASSERT_TRUE(digest.ok());
  EXPECT_EQ(digest->samples, 10'000);
  EXPECT_EQ(digest->t_s.size(), 1000u);
  EXPECT_EQ(digest->t_s[1], s.samples[10].t_s);
  EXPECT_DOUBLE_EQ(digest->speed_m_per_s[1], s.samples[10].hand_velocity.norm());
}

}  // namespace
}  // namespace bead::server
