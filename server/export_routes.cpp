#include "server/export_routes.hpp"

#include <atomic>
#include <memory>

#include "server/pdf_renderer.hpp"
#include "server/route_helpers.hpp"
#include "server/session_export.hpp"

namespace bead::server {
namespace {

using engine::Error;
using engine::Result;

// PDFs being rendered. Each holds an io thread for a second or two (chromium), so there are
// fewer slots than io threads: one is always free for the other requests (e-stop included).
struct PdfSlots {
  std::atomic<int> used{0};
  int max = 0;
};

// A slot for the life of this object, when one was free.
class PdfSlot {
 public:
  explicit PdfSlot(PdfSlots& slots) : slots_(slots) {
    taken_ = slots_.used.fetch_add(1) < slots_.max;
    if (!taken_) slots_.used.fetch_sub(1);
  }
  ~PdfSlot() {
    if (taken_) slots_.used.fetch_sub(1);
  }
  PdfSlot(const PdfSlot&) = delete;
  PdfSlot& operator=(const PdfSlot&) = delete;
  bool taken() const { return taken_; }

 private:
  PdfSlots& slots_;
  bool taken_ = false;
};

Response attachment(Response r, const std::string& file_name) {
  r.set(http::field::content_disposition, "attachment; filename=\"" + file_name + "\"");
  return r;
}

Reply export_reply(SessionService& service, std::int64_t id, std::string_view format,
                   std::optional<std::string_view> table) {
  auto request = parse_export_request(id, format, table);
  if (!request) return error_reply(request.error());
  auto stream = service.export_session(*request);
  if (!stream) return error_reply(stream.error());
  Response head{http::status::ok, 11};
  head.set(http::field::content_type, export_content_type(*request));
  return Reply(attachment(std::move(head), export_file_name(*request)),
               std::shared_ptr<BodyStream>(std::move(*stream)));
}

// The report as HTML, or as a PDF printed by chromium; `name` for the file ("session-3").
// `render` makes the HTML; it is not called for a bad format.
template <class Render>
Reply report_reply(Render render, std::string_view format, const std::string& name,
                   PdfSlots& slots) {
  if (format != "html" && format != "pdf")
    return error_reply(Error{"invalid_field", "format must be \"html\" or \"pdf\"", "format"});
  const Result<std::string> html = render();
  if (!html) return error_reply(html.error());
  if (format == "html") return text_response(http::status::ok, *html, "text/html; charset=utf-8");
  if (slots.max <= 0)
    return error_reply(Error{"pdf_unavailable",
                             "PDF reports need bead serve --io-threads 2 or more; the HTML report "
                             "(format=html) prints as well",
                             ""});
  Result<std::string> pdf = Error{"busy", "", ""};
  {
    const PdfSlot slot(slots);
    if (!slot.taken()) {
      Response busy = error_reply(
          Error{"busy", "other PDFs are being rendered; try again in a few seconds", ""});
      busy.set(http::field::retry_after, "5");
      return busy;
    }
    pdf = html_to_pdf(*html);
  }
  if (!pdf) return error_reply(pdf.error());
  return attachment(text_response(http::status::ok, std::move(*pdf), "application/pdf"),
                    name + "-report.pdf");
}

// GET `pattern`?format=html|pdf: the report `render` makes for the {id}.
template <class Render>
void add_report_route(Router& router, std::string_view pattern, std::string file_prefix,
                      std::shared_ptr<PdfSlots> slots, Render render) {
  router.add(http::verb::get, pattern, with_id([=](const RequestContext& c, std::int64_t id) {
               return report_reply([&] { return render(id); },
                                   c.params.query_param("format").value_or("html"),
                                   file_prefix + std::to_string(id), *slots);
             }));
}

}  // namespace

void add_export_routes(Router& router, SessionService& service, int max_pdf_renders) {
  router.add(http::verb::get, "/api/sessions/{id}/export",
             with_id([&service](const RequestContext& c, std::int64_t id) {
               return export_reply(service, id, c.params.query_param("format").value_or("json"),
                                   c.params.query_param("table"));
             }));
  router.add(
      http::verb::get, "/api/sessions/{id}/telemetry",
      with_id([&service](const RequestContext& c, std::int64_t id) {
        if (c.params.query_param("format").value_or("csv") != "csv")
          return Reply(error_reply(Error{"invalid_field", "format must be \"csv\"", "format"}));
        return export_reply(service, id, "csv", "telemetry");
      }));
  auto slots = std::make_shared<PdfSlots>();
  slots->max = max_pdf_renders;
  add_report_route(router, "/api/sessions/{id}/report", "session-", slots,
                   [&service](std::int64_t id) { return service.session_report(id); });
  add_report_route(router, "/api/patients/{id}/report", "patient-", slots,
                   [&service](std::int64_t id) { return service.patient_report(id); });
}

}  // namespace bead::server
