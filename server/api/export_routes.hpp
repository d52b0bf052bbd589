#pragma once

#include "server/api/services.hpp"
#include "server/http/router.hpp"

namespace bead::server {

// GET /api/sessions/{id}/export (streamed JSON or CSV), /api/sessions/{id}/telemetry (the
// telemetry CSV), /api/sessions/{id}/report and /api/patients/{id}/report (HTML, or PDF with
// format=pdf); docs/api.md "Exports" and "Reports". Each kind has its limit of how many are made
// at once, checked before any work (more: 503 busy, Retry-After); they run on the work pool.
struct ReportLimits {
  int pdf = 2;      // PDFs being printed (a chromium each); 0: PDFs are refused
  int html = 2;     // HTML reports being rendered (the PDFs' HTML included)
  int export_ = 4;  // exports being streamed (JSON, CSV), for the length of the download
};

void add_export_routes(Router& router, Services& services, const ReportLimits& limits = {});

}  // namespace bead::server
