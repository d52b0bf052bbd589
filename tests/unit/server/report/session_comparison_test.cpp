#include "server/report/session_comparison.hpp"

#include <gtest/gtest.h>

namespace bead::server {
namespace {

db::SessionRecord session(std::int64_t id, int done, int reached) {
  db::SessionRecord s;
  s.id = id;
  s.state = engine::SessionState::completed;
  s.created_at = "2026-12-0" + std::to_string(id) + "T10:00:00Z";
  s.reaches_done = done;
  s.reaches_reached = reached;
  return s;
}

db::TrialRow reach(engine::TherapyMode mode, const std::string& metrics) {
  db::TrialRow row;
  row.trial.mode = mode;
  row.metrics_json = metrics;
  row.analysis_version = 1;
  return row;
}

using engine::TherapyMode;

TEST(SessionComparison, TheLastEarlierSessionWithReachesInTheSameModeWithTheChangeInWords) {
  const auto current = session(4, 10, 9);
  const std::vector<db::SessionRecord> newest_first = {session(5, 2, 2), current, session(3, 4, 4),
                                                       session(2, 10, 5), session(1, 8, 8)};
  const std::map<std::int64_t, std::vector<db::TrialRow>> trials = {
      {5, {reach(TherapyMode::active, R"({"movement_time_s": 9})")}},
      // Only passive reaches: the robot's movement says nothing of the patient's.
      {3, {reach(TherapyMode::passive, R"({"movement_time_s": 1.0})")}},
      {2,
       {reach(TherapyMode::active, R"({"movement_time_s": 2.4, "endpoint_error_m": 0.010})"),
        reach(TherapyMode::active, R"({"movement_time_s": 2.0, "endpoint_error_m": 0.010})")}},
      {1, {reach(TherapyMode::active, R"({"movement_time_s": 3.0})")}}};
  const std::vector<db::TrialRow> now = {
      reach(TherapyMode::active, R"({"movement_time_s": 1.8, "endpoint_error_m": 0.011})"),
      reach(TherapyMode::passive, R"({"movement_time_s": 1.0})"),
      reach(TherapyMode::active, R"({"movement_time_s": 1.6, "endpoint_error_m": 0.011})")};
  const auto c = compare_with_previous(current, now, newest_first,
                                       [&](std::int64_t id) { return trials.at(id); });
  EXPECT_EQ(c.mode, "active");
  EXPECT_EQ(c.previous_session.id, 2);
  EXPECT_DOUBLE_EQ(c.current["movement_time_s"].get<double>(), 1.7);
  EXPECT_DOUBLE_EQ(c.previous["movement_time_s"].get<double>(), 2.2);
  EXPECT_DOUBLE_EQ(c.current_success, 0.9);
  EXPECT_DOUBLE_EQ(c.previous_success, 0.5);

  const std::string html = comparison_section(c);
  EXPECT_NE(html.find("Session #2"), std::string::npos);
  EXPECT_NE(html.find("Active reaches"), std::string::npos) << html;
  EXPECT_NE(html.find("\u22120.50 s, better"), std::string::npos) << html;  // movement time
  EXPECT_NE(html.find("+40 %, better"), std::string::npos) << html;         // success
  EXPECT_NE(html.find("about the same"), std::string::npos) << html;        // 1.1 vs 1.0 cm
}

TEST(SessionComparison, AFirstSessionSaysThereIsNothingToCompareWith) {
  const auto current = session(1, 3, 3);
  const auto c = compare_with_previous(
      current, {reach(TherapyMode::active_assisted, R"({"movement_time_s": 2})")}, {current},
      [](std::int64_t) { return std::vector<db::TrialRow>{}; });
  EXPECT_EQ(c.mode, "active_assisted");
  EXPECT_TRUE(c.previous.is_null());
  EXPECT_NE(comparison_section(c).find("No earlier session"), std::string::npos);
}

}  // namespace
}  // namespace bead::server
