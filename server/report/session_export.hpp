// Exports of one stored session (docs/api.md "Exports"), for GET /api/sessions/{id}/export and
// `bead export`. JSON: the session with its plan, the patient, trials with metrics, events and
// the telemetry as rows in `columns` order. CSV: one table per file (telemetry, trials or
// events), one header row.
//
// The telemetry is read from the database a page of blocks at a time as the stream is
// consumed, each page in a short read transaction of its own, so an export of any length takes
// constant memory and never holds the recording writer up.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "engine/core/result.hpp"
#include "engine/device/robot_config.hpp"
#include "server/http/body_stream.hpp"
#include "server/json/plan_cache.hpp"

namespace bead::server {

enum class ExportFormat { json, csv };
enum class ExportTable { telemetry, trials, events };

struct ExportRequest {
  std::int64_t session_id = 0;
  ExportFormat format = ExportFormat::json;
  ExportTable table = ExportTable::telemetry;  // CSV only
};

// The request from its text form: format "json" | "csv"; table "telemetry" | "trials" |
// "events", only with csv (default telemetry). Errors name the field ("format", "table").
engine::Result<ExportRequest> parse_export_request(std::int64_t session_id, std::string_view format,
                                                   std::optional<std::string_view> table);

// "session-12.json", "session-12-trials.csv", ...
std::string export_file_name(const ExportRequest& request);
// "application/json" or "text/csv; charset=utf-8".
std::string export_content_type(const ExportRequest& request);

// Opens `db_path` with a connection of its own and reads the session ("not_found", field "id",
// when there is none) and what is small; the telemetry follows as the stream is read.
// `read_only`: the file must exist and is never migrated or written (`bead export`).
// The session's plan comes from `plans` (or is loaded for `robot`).
engine::Result<std::unique_ptr<BodyStream>> open_session_export(const std::string& db_path,
                                                                const ExportRequest& request,
                                                                PlanCache& plans,
                                                                bool read_only = false);
engine::Result<std::unique_ptr<BodyStream>> open_session_export(const std::string& db_path,
                                                                const ExportRequest& request,
                                                                const engine::RobotConfig& robot,
                                                                bool read_only = false);

}  // namespace bead::server
