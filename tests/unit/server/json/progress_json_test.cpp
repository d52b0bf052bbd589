#include "server/json/progress_json.hpp"

#include <gtest/gtest.h>

namespace bead::server {
namespace {

using nlohmann::json;

TEST(ProgressJson, MediansPerSessionInTheGivenOrder) {
  SessionTrials first{7, "2026-12-01T10:00:00Z", "completed", {}, "2026-12-01T10:05:00Z"};
  for (double t : {1.0, 3.0, 2.0})
    first.trials.push_back(
        {"active", {{"movement_time_s", t}, {"min_jerk_fit", {{"residual_area_m2", t / 1000}}}}});
  SessionTrials second{9, "2026-12-08T10:00:00Z", "stopped", {}, std::nullopt};
  second.trials.push_back(
      {"active", {{"movement_time_s", 1.0}, {"choice_correct", true}, {"sparc", nullptr}}});
  second.trials.push_back({"active", {{"movement_time_s", 2.0}, {"choice_correct", false}}});
  SessionTrials empty{11, "2026-12-09T10:00:00Z", "aborted", {}, std::nullopt};
  const json p = progress_json(3, {first, second, empty});
  EXPECT_EQ(p["patient_id"], 3);
  ASSERT_EQ(p["sessions"].size(), 3u);
  EXPECT_EQ(p["sessions"][0]["session_id"], 7);
  EXPECT_EQ(p["sessions"][0]["trials"], 3);
  EXPECT_EQ(p["sessions"][0]["medians"]["movement_time_s"], 2.0);
  EXPECT_DOUBLE_EQ(p["sessions"][0]["medians"]["min_jerk_fit.residual_area_m2"].get<double>(),
                   0.002);
  // An even count: the mean of the middle two; a boolean as the share that is true.
  EXPECT_EQ(p["sessions"][1]["medians"]["movement_time_s"], 1.5);
  EXPECT_EQ(p["sessions"][1]["medians"]["choice_correct"], 0.5);  // the share chosen right
  EXPECT_FALSE(p["sessions"][1]["medians"].contains("sparc"));    // null in its only trial
  EXPECT_TRUE(p["sessions"][2]["medians"].empty());
  EXPECT_EQ(p["metrics"].size(), progress_metric_names().size());
  // Dated by the start, by the creation when it never started; an aborted session is marked.
  EXPECT_EQ(p["sessions"][0]["date"], "2026-12-01T10:05:00Z");
  EXPECT_EQ(p["sessions"][1]["date"], "2026-12-08T10:00:00Z");
  EXPECT_EQ(p["sessions"][1]["ended_early"], false);
  EXPECT_EQ(p["sessions"][2]["ended_early"], true);
}

TEST(ProgressJson, EachModeHasItsOwnMedians) {
  SessionTrials mixed{5, "2026-12-01T10:00:00Z", "completed", {}, std::nullopt};
  // The robot moved the arm in the passive reaches: fast and smooth whatever the patient does.
  for (double t : {1.0, 1.2}) mixed.trials.push_back({"passive", {{"movement_time_s", t}}});
  for (double t : {3.0, 4.0, 5.0}) mixed.trials.push_back({"active", {{"movement_time_s", t}}});
  const json p = progress_json(1, {mixed});
  const json& s = p["sessions"][0];
  EXPECT_EQ(s["modes"]["passive"]["trials"], 2);
  EXPECT_DOUBLE_EQ(s["modes"]["passive"]["medians"]["movement_time_s"].get<double>(), 1.1);
  EXPECT_EQ(s["modes"]["active"]["trials"], 3);
  EXPECT_DOUBLE_EQ(s["modes"]["active"]["medians"]["movement_time_s"].get<double>(), 4.0);
  EXPECT_FALSE(s["modes"].contains("active_assisted"));
  EXPECT_DOUBLE_EQ(s["medians"]["movement_time_s"].get<double>(), 3.0);  // pooled, all five
}

}  // namespace
}  // namespace bead::server
