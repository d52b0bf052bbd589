#pragma once

#include "server/router.hpp"
#include "server/session_service.hpp"

namespace bead::server {

// GET /api/sessions/{id}/export (streamed JSON or CSV), /api/sessions/{id}/telemetry (the
// telemetry CSV), /api/sessions/{id}/report and /api/patients/{id}/report (HTML, or PDF with
// format=pdf); docs/api.md "Exports" and "Reports". At most `max_pdf_renders` PDFs are printed
// at once (each on the io thread that asked); 0: PDFs are refused.
void add_export_routes(Router& router, SessionService& service, int max_pdf_renders);

}  // namespace bead::server
