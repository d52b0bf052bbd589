#include "server/report/session_export.hpp"

#include <algorithm>
#include <nlohmann/json.hpp>
#include <vector>

#include "db/store.hpp"
#include "server/http/http_types.hpp"
#include "server/json/analysis_json.hpp"
#include "server/json/json_csv.hpp"
#include "server/json/plan_cache.hpp"
#include "server/json/record_json.hpp"
#include "server/json/telemetry_frames.hpp"
#include "server/report/telemetry_rows.hpp"

namespace bead::server {
namespace {

using engine::Error;
using engine::Result;
using nlohmann::json;

constexpr int kBlocksPerPiece = 20;  // 2,000 samples at 100 per block: ~0.4 MB of CSV

// The text before the telemetry rows, the rows (read page by page), and the text after them.
class TelemetryExport final : public BodyStream {
 public:
  enum class Rows { none, csv, json_array };

  TelemetryExport(db::Store store, std::int64_t session_id, std::string head, Rows rows,
                  std::string tail)
      : store_(std::move(store)),
        session_id_(session_id),
        head_(std::move(head)),
        rows_(rows),
        tail_(std::move(tail)) {}

  Result<bool> next(std::string& out) override {
    if (!head_sent_) {
      out += head_;
      head_ = {};
      head_sent_ = true;
      if (rows_ != Rows::none) return true;
    }
    if (rows_ != Rows::none && !rows_done_) {
      auto last = store_.for_each_sample_after(session_id_, last_seq_, kBlocksPerPiece,
                                               [&](const engine::Sample& s) {
                                                 if (rows_ == Rows::csv) {
                                                   append_telemetry_csv_row(out, s);
                                                   return;
                                                 }
                                                 if (!first_row_) out.push_back(',');
                                                 first_row_ = false;
                                                 append_telemetry_json_row(out, s);
                                               });
      if (!last) return last.error();
      if (*last) {
        last_seq_ = **last;
        return true;
      }
      rows_done_ = true;
    }
    out += tail_;
    return false;
  }

 private:
  db::Store store_;
  std::int64_t session_id_;
  std::string head_;
  Rows rows_;
  std::string tail_;
  bool head_sent_ = false;
  bool rows_done_ = false;
  bool first_row_ = true;
  std::int64_t last_seq_ = -1;
};

// Rows of flattened JSON objects as CSV: the columns are `first`, then those of `columns_of`,
// then any further ones in the order they first appear.
std::string objects_csv(const std::vector<json>& objects, std::vector<std::string> first,
                        const std::vector<json>& columns_of) {
  std::vector<std::string> columns = std::move(first);
  std::vector<std::vector<CsvCell>> rows;
  auto add_columns = [&columns](const std::vector<CsvCell>& cells) {
    for (const auto& cell : cells)
      if (std::find(columns.begin(), columns.end(), cell.first) == columns.end())
        columns.push_back(cell.first);
  };
  for (const json& j : columns_of) {
    std::vector<CsvCell> cells;
    flatten_json("", j, cells);
    add_columns(cells);
  }
  for (const json& j : objects) {
    std::vector<CsvCell> cells;
    flatten_json("", j, cells);
    add_columns(cells);
    rows.push_back(std::move(cells));
  }
  std::string out;
  for (std::size_t c = 0; c < columns.size(); ++c) out += (c ? "," : "") + csv_field(columns[c]);
  out += '\n';
  for (const auto& cells : rows) {
    for (std::size_t c = 0; c < columns.size(); ++c) {
      if (c) out += ',';
      const auto it = std::find_if(cells.begin(), cells.end(),
                                   [&](const CsvCell& cell) { return cell.first == columns[c]; });
      if (it != cells.end()) out += csv_field(it->second);
    }
    out += '\n';
  }
  return out;
}

// A trial as a CSV row: one without an interception has empty cells in the interception's
// columns, not a column of its own.
json trial_csv_shape(json trial) {
  if (auto m = trial.find("metrics"); m != trial.end() && m->is_object()) {
    if (auto ip = m->find("interception"); ip != m->end() && ip->is_null()) m->erase(ip);
  }
  return trial;
}

// The columns every trials CSV has, whatever its trials' metrics.
std::vector<json> trial_columns() {
  engine::TrialMetrics analysed;
  analysed.movement = engine::MovementMetrics{};
  analysed.interception = engine::Interception{0.0, Eigen::Vector3d::Zero(), 0.0, 0.0};
  json ok = trial_to_json(engine::TrialRecord{});
  ok["analysis_version"] = 0;
  ok["metrics"] = trial_metrics_to_json(analysed);
  json failed = ok;
  failed["metrics"] = trial_metrics_to_json(engine::TrialMetrics{});
  return {ok, trial_csv_shape(failed)};
}

}  // namespace

Result<ExportRequest> parse_export_request(std::int64_t session_id, std::string_view format,
                                           std::optional<std::string_view> table) {
  ExportRequest r;
  r.session_id = session_id;
  if (format == "json") {
    r.format = ExportFormat::json;
  } else if (format == "csv") {
    r.format = ExportFormat::csv;
  } else {
    return Error{engine::ErrorCode::invalid_field, "format must be \"json\" or \"csv\"", "format"};
  }
  if (!table) return r;
  if (r.format == ExportFormat::json)
    return Error{engine::ErrorCode::invalid_field,
                 "table applies to format=csv only; the JSON export holds every table", "table"};
  if (*table == "telemetry") {
    r.table = ExportTable::telemetry;
  } else if (*table == "trials") {
    r.table = ExportTable::trials;
  } else if (*table == "events") {
    r.table = ExportTable::events;
  } else {
    return Error{engine::ErrorCode::invalid_field,
                 "table must be \"telemetry\", \"trials\" or \"events\"", "table"};
  }
  return r;
}

std::string export_file_name(const ExportRequest& r) {
  const std::string base = "session-" + std::to_string(r.session_id);
  if (r.format == ExportFormat::json) return base + ".json";
  switch (r.table) {
    case ExportTable::trials:
      return base + "-trials.csv";
    case ExportTable::events:
      return base + "-events.csv";
    case ExportTable::telemetry:
      break;
  }
  return base + "-telemetry.csv";
}

std::string export_content_type(const ExportRequest& r) {
  return r.format == ExportFormat::json ? "application/json" : "text/csv; charset=utf-8";
}

Result<std::unique_ptr<BodyStream>> open_session_export(const std::string& db_path,
                                                        const ExportRequest& request,
                                                        const engine::RobotConfig& robot,
                                                        bool read_only) {
  PlanCache plans(robot, 1);
  return open_session_export(db_path, request, plans, read_only);
}

Result<std::unique_ptr<BodyStream>> open_session_export(const std::string& db_path,
                                                        const ExportRequest& request,
                                                        PlanCache& plans, bool read_only) {
  Result<db::Store> store = Error{engine::ErrorCode::db_error, "not opened", ""};
  if (read_only) {
    auto database = db::Database::open_existing_read_only(db_path);
    if (!database) return database.error();
    store = db::Store(std::move(*database));
  } else {
    store = db::Store::open(db_path);
  }
  if (!store) return store.error();
  const std::int64_t id = request.session_id;
  auto session = store->get_session(id);
  if (!session) return session.error();
  using Rows = TelemetryExport::Rows;

  if (request.format == ExportFormat::csv && request.table == ExportTable::telemetry) {
    return std::unique_ptr<BodyStream>(
        new TelemetryExport(std::move(*store), id, telemetry_csv_header(), Rows::csv, ""));
  }
  auto trials = store->list_trials(id);
  if (!trials) return trials.error();
  auto events = store->list_events(id);
  if (!events) return events.error();
  std::vector<json> trial_list, event_list;
  const bool csv_rows = request.format == ExportFormat::csv;
  for (const auto& row : *trials)
    trial_list.push_back(csv_rows ? trial_csv_shape(trial_row_json(row)) : trial_row_json(row));
  for (const auto& row : *events) event_list.push_back(event_row_json(row));

  if (request.format == ExportFormat::csv) {
    std::string csv = request.table == ExportTable::trials
                          ? objects_csv(trial_list,
                                        {"index", "exercise", "repetition", "kind", "mode",
                                         "is_return", "outcome", "completed", "start_s", "end_s"},
                                        trial_columns())
                          : objects_csv(event_list, {"t_s", "kind", "state", "value"},
                                        {event_row_json(db::EventRow{})});
    return std::unique_ptr<BodyStream>(
        new TelemetryExport(std::move(*store), id, std::move(csv), Rows::none, ""));
  }
  auto patient = store->get_patient(session->patient_id);
  if (!patient) return patient.error();
  json columns = json::array();
  for (const auto name : telemetry_columns()) columns.push_back(std::string(name));
  // The document up to the telemetry rows, written member by member so that the samples
  // come last and their array can be left open for the rows.
  const auto plan = plans.get(session->plan_id, session->plan_json);
  const engine::MovementSchedule* schedule = schedule_of(plan);
  std::string head = "{\"format\":\"bead-session-export\",\"version\":1,\"session\":" +
                     dump_json(stored_session_json(*session, schedule)) +
                     ",\"patient\":" + dump_json(patient_json(*patient)) +
                     ",\"trials\":" + dump_json(trial_list) +
                     ",\"events\":" + dump_json(event_list) +
                     ",\"telemetry\":{\"columns\":" + dump_json(columns) + ",\"samples\":[";
  return std::unique_ptr<BodyStream>(
      new TelemetryExport(std::move(*store), id, std::move(head), Rows::json_array, "]}}\n"));
}

}  // namespace bead::server
