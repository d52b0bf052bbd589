#include "server/api/export_routes.hpp"

#include <memory>
#include <optional>

#include "server/api/route_helpers.hpp"
#include "server/api/stored_records.hpp"
#include "server/http/concurrency_limit.hpp"
#include "server/report/patient_report.hpp"
#include "server/report/pdf_renderer.hpp"
#include "server/report/session_export.hpp"
#include "server/report/session_report.hpp"

namespace bead::server {
namespace {

using engine::Error;
using engine::Result;

using Limit = std::shared_ptr<ConcurrencyLimit>;

Response busy(std::string what) {
  Response res = error_reply(
      Error{engine::ErrorCode::busy, std::move(what) + "; try again in a few seconds", ""});
  res.set(http::field::retry_after, "5");
  return res;
}

// An export's stream that holds its slot until the download ends.
class LimitedStream final : public BodyStream {
 public:
  LimitedStream(std::unique_ptr<BodyStream> inner, std::unique_ptr<ConcurrencyLimit::Slot> slot)
      : inner_(std::move(inner)), slot_(std::move(slot)) {}
  engine::Result<bool> next(std::string& out) override { return inner_->next(out); }

 private:
  std::unique_ptr<BodyStream> inner_;
  std::unique_ptr<ConcurrencyLimit::Slot> slot_;
};

struct Limits {
  Limit pdf, html, exports;
};

Response attachment(Response r, const std::string& file_name) {
  r.set(http::field::content_disposition, "attachment; filename=\"" + file_name + "\"");
  return r;
}

Reply export_reply(Services& services, std::int64_t id, std::string_view format,
                   std::optional<std::string_view> table, const Limit& limit) {
  auto request = parse_export_request(id, format, table);
  if (!request) return error_reply(request.error());
  auto slot = std::make_unique<ConcurrencyLimit::Slot>(limit);
  if (!slot->taken())
    return busy("at most " + std::to_string(limit->max()) + " exports are made at once");
  services.sessions->settle(id);
  auto opened = open_session_export(services.db_path, *request, services.plans);
  if (!opened) return error_reply(opened.error());
  auto stream = std::make_unique<LimitedStream>(std::move(*opened), std::move(slot));
  Response head{http::status::ok, 11};
  head.set(http::field::content_type, export_content_type(*request));
  return Reply(attachment(std::move(head), export_file_name(*request)),
               std::shared_ptr<BodyStream>(std::move(stream)));
}

// The report as HTML, or as a PDF printed by chromium; `name` for the file ("session-3").
// `render` makes the HTML; it is not called for a bad format.
template <class Render>
Reply report_reply(Render render, std::string_view format, const std::string& name,
                   const Limits& limits) {
  if (format != "html" && format != "pdf")
    return error_reply(
        Error{engine::ErrorCode::invalid_field, "format must be \"html\" or \"pdf\"", "format"});
  if (format == "pdf" && limits.pdf->max() <= 0)
    return error_reply(Error{engine::ErrorCode::pdf_unavailable,
                             "PDF reports are switched off on this server; the HTML report "
                             "(format=html) prints as well",
                             ""});
  // Both slots before any work: a flood is refused, not rendered and then refused.
  std::optional<ConcurrencyLimit::Slot> pdf_slot;
  if (format == "pdf") {
    pdf_slot.emplace(limits.pdf);
    if (!pdf_slot->taken()) return busy("other PDFs are being printed");
  }
  Result<std::string> html = Error{engine::ErrorCode::busy, "", ""};
  {
    const ConcurrencyLimit::Slot html_slot(limits.html);
    if (!html_slot.taken()) return busy("other reports are being made");
    html = render();
  }
  if (!html) return error_reply(html.error());
  if (format == "html") return text_response(http::status::ok, *html, "text/html; charset=utf-8");
  Result<std::string> pdf = html_to_pdf(*html);
  if (!pdf) return error_reply(pdf.error());
  return attachment(text_response(http::status::ok, std::move(*pdf), "application/pdf"),
                    name + "-report.pdf");
}

// GET `pattern`?format=html|pdf: the report `render` makes for the {id}.
template <class Render>
void add_report_route(Router& router, std::string_view pattern, std::string file_prefix,
                      Limits limits, Render render) {
  router.add(http::verb::get, pattern, with_id([=](const RequestContext& c, std::int64_t id) {
               return report_reply([&] { return render(id); },
                                   c.params.query_param("format").value_or("html"),
                                   file_prefix + std::to_string(id), limits);
             }));
}

// The patient, their sessions and their progress, as one printable page.
Result<std::string> patient_report(Services& services, std::int64_t patient_id) {
  auto patient = services.patients.get_patient(patient_id);
  if (!patient) return patient.error();
  auto sessions = services.sessions->list_patient_sessions(patient_id);
  if (!sessions) return sessions.error();
  auto progress = patient_progress(services.store, patient_id);
  if (!progress) return progress.error();
  auto scores = services.patients.list_scores(patient_id);
  if (!scores) return scores.error();
  return patient_report_html(*patient, sessions->at("sessions"), *progress, *scores);
}

}  // namespace

void add_export_routes(Router& router, Services& services, const ReportLimits& limits) {
  const Limits shared{std::make_shared<ConcurrencyLimit>(limits.pdf),
                      std::make_shared<ConcurrencyLimit>(limits.html),
                      std::make_shared<ConcurrencyLimit>(limits.export_)};
  router.add(http::verb::get, "/api/sessions/{id}/export",
             with_id([&services, shared](const RequestContext& c, std::int64_t id) {
               return export_reply(services, id, c.params.query_param("format").value_or("json"),
                                   c.params.query_param("table"), shared.exports);
             }));
  router.add(http::verb::get, "/api/sessions/{id}/telemetry",
             with_id([&services, shared](const RequestContext& c, std::int64_t id) {
               if (c.params.query_param("format").value_or("csv") != "csv")
                 return Reply(error_reply(
                     Error{engine::ErrorCode::invalid_field, "format must be \"csv\"", "format"}));
               return export_reply(services, id, "csv", "telemetry", shared.exports);
             }));
  add_report_route(router, "/api/sessions/{id}/report", "session-", shared,
                   [&services](std::int64_t id) {
                     services.sessions->settle(id);
                     return render_session_report(services.db_path, id, services.plans);
                   });
  add_report_route(router, "/api/patients/{id}/report", "patient-", shared,
                   [&services](std::int64_t id) { return patient_report(services, id); });
}

}  // namespace bead::server
