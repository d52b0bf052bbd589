#include "server/report/session_export.hpp"

#include <gtest/gtest.h>

#include <charconv>
#include <nlohmann/json.hpp>
#include <sstream>

#include "server/report/telemetry_rows.hpp"
#include "tests/unit/server/stored_session.hpp"

namespace bead::server {
namespace {

using nlohmann::json;
using testing::StoredSession;

// Every piece of the export, and the largest piece's size.
std::string read_all(BodyStream& stream, std::size_t* largest = nullptr, int* pieces = nullptr) {
  std::string all, piece;
  for (;;) {
    piece.clear();
    auto more = stream.next(piece);
    EXPECT_TRUE(more.ok()) << more.error().message;
    if (!more) return all;
    if (largest) *largest = std::max(*largest, piece.size());
    if (pieces) ++*pieces;
    all += piece;
    if (!*more) return all;
  }
}

std::string export_text(const StoredSession& s, ExportFormat format,
                        ExportTable table = ExportTable::telemetry) {
  auto stream = open_session_export(s.db_path, ExportRequest{s.session_id, format, table},
                                    engine::RobotConfig{});
  EXPECT_TRUE(stream.ok()) << stream.error().message;
  return stream ? read_all(**stream) : "";
}

double number(std::string_view cell) {
  double v = 0.0;
  std::from_chars(cell.data(), cell.data() + cell.size(), v);
  return v;
}

TEST(ExportRequest, ParsesFormatAndTableAndNamesTheBadField) {
  auto r = parse_export_request(3, "csv", "trials");
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->format, ExportFormat::csv);
  EXPECT_EQ(r->table, ExportTable::trials);
  EXPECT_EQ(export_file_name(*r), "session-3-trials.csv");
  EXPECT_EQ(export_file_name(*parse_export_request(3, "json", std::nullopt)), "session-3.json");
  EXPECT_EQ(export_content_type(*parse_export_request(3, "csv", std::nullopt)),
            "text/csv; charset=utf-8");
  EXPECT_EQ(parse_export_request(3, "xml", std::nullopt).error().field, "format");
  EXPECT_EQ(parse_export_request(3, "csv", "samples").error().field, "table");
  EXPECT_EQ(parse_export_request(3, "json", "trials").error().field, "table");
}

TEST(SessionExport, JsonHoldsEverythingAndTheSamplesBitForBit) {
  const StoredSession s;
  const json doc = json::parse(export_text(s, ExportFormat::json));
  EXPECT_EQ(doc["format"], "bead-session-export");
  EXPECT_EQ(doc["session"]["id"], s.session_id);
  EXPECT_EQ(doc["session"]["plan"]["exercises"].size(), 1u);
  EXPECT_FALSE(doc["session"]["movements"].empty());
  EXPECT_EQ(doc["patient"]["display_name"], "Ann <b>Example</b> & co");
  ASSERT_EQ(doc["trials"].size(), 2u);
  EXPECT_EQ(doc["trials"][0]["metrics"]["sparc"], -1.5);
  EXPECT_EQ(doc["events"].size(), 3u);
  const json& columns = doc["telemetry"]["columns"];
  ASSERT_EQ(columns.size(), telemetry_columns().size());
  EXPECT_EQ(columns[0], "t_s");
  const json& rows = doc["telemetry"]["samples"];
  ASSERT_EQ(rows.size(), s.samples.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const engine::Sample& e = s.samples[i];
    const json& r = rows[i];
    ASSERT_EQ(r[0].get<double>(), e.t_s) << i;
    ASSERT_EQ(r[1].get<double>(), e.hand_position.x()) << i;
    ASSERT_EQ(r[6].get<double>(), e.hand_velocity.z()) << i;
    ASSERT_EQ(r[9].get<double>(), e.interaction_force.z()) << i;
    ASSERT_EQ(r[12].get<double>(), e.bead_position.z()) << i;
    ASSERT_EQ(r[15].get<double>(), e.command_force.z()) << i;
    ASSERT_EQ(r[16].get<int>(), e.trial_index) << i;
    ASSERT_EQ(r[17].get<std::string>(), to_string(e.state)) << i;
    ASSERT_EQ(r[18].get<int>(), e.safety_flags) << i;
  }
}

TEST(SessionExport, TelemetryCsvHasOneHeaderAndOneExactRowPerSample) {
  const StoredSession s;
  std::istringstream in(export_text(s, ExportFormat::csv));
  std::string line;
  ASSERT_TRUE(std::getline(in, line));
  EXPECT_EQ(line + "\n", telemetry_csv_header());
  std::size_t n = 0;
  while (std::getline(in, line)) {
    ASSERT_LT(n, s.samples.size());
    std::vector<std::string> cells;
    std::stringstream row(line);
    for (std::string cell; std::getline(row, cell, ',');) cells.push_back(cell);
    ASSERT_EQ(cells.size(), 19u) << line;
    EXPECT_EQ(number(cells[0]), s.samples[n].t_s);
    EXPECT_EQ(number(cells[3]), s.samples[n].hand_position.z());
    EXPECT_EQ(number(cells[15]), s.samples[n].command_force.z());
    EXPECT_EQ(cells[17], to_string(s.samples[n].state));
    ++n;
  }
  EXPECT_EQ(n, s.samples.size());
}

TEST(SessionExport, StreamsInBoundedPieces) {
  const StoredSession s(30'000);
  auto stream = open_session_export(
      s.db_path, ExportRequest{s.session_id, ExportFormat::csv, ExportTable::telemetry}, {});
  ASSERT_TRUE(stream.ok());
  std::size_t largest = 0;
  int pieces = 0;
  const std::string all = read_all(**stream, &largest, &pieces);
  EXPECT_GT(all.size(), 5'000'000u);
  EXPECT_GE(pieces, 10);
  EXPECT_LT(largest, 1'000'000u) << "one piece holds at most a page of blocks";
}

TEST(SessionExport, TrialsAndEventsCsvHaveTheirColumnsFirst) {
  const StoredSession s;
  const std::string trials = export_text(s, ExportFormat::csv, ExportTable::trials);
  EXPECT_EQ(trials.rfind("index,exercise,repetition,kind,mode,is_return,outcome,completed,", 0), 0u)
      << trials.substr(0, 200);
  EXPECT_NE(trials.find("metrics_sparc"), std::string::npos);
  EXPECT_NE(trials.find("metrics_min_jerk_fit_adequate"), std::string::npos);
  // The error message holds a comma and quotes: one quoted field.
  EXPECT_NE(trials.find("\"no movement found, \"\"x\"\"\""), std::string::npos) << trials;
  EXPECT_EQ(std::count(trials.begin(), trials.end(), '\n'), 3);

  const std::string events = export_text(s, ExportFormat::csv, ExportTable::events);
  EXPECT_EQ(events.rfind("t_s,kind,state,value,created_at\n0,state_changed,running,0,", 0), 0u)
      << events;
  EXPECT_NE(events.find("1.25,force_clamped,,120.5,"), std::string::npos) << events;
}

TEST(SessionExport, UnknownSessionAndMissingFileAreErrors) {
  const StoredSession s(10);
  auto missing = open_session_export(s.db_path, ExportRequest{s.session_id + 1}, {});
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().code, "not_found");
  EXPECT_FALSE(open_session_export(s.dir.file("none.db"), ExportRequest{1}, {}, true).ok());
  EXPECT_FALSE(std::filesystem::exists(s.dir.file("none.db")));
}

}  // namespace
}  // namespace bead::server
