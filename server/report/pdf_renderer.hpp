// HTML to PDF with Debian's chromium in headless mode (one process per document, in a
// temporary directory of its own that is removed afterwards).
#pragma once

#include <chrono>
#include <string>

#include "engine/core/result.hpp"

namespace bead::server {

struct PdfConfig {
  std::string chromium = "chromium";  // looked up on PATH
  std::chrono::seconds timeout{60};   // then the browser is killed: "pdf_failed"
};

// The PDF bytes of `html` printed on A4 without header and footer. Errors: "pdf_unavailable"
// when chromium cannot be started, "pdf_failed" when it fails, times out or writes no PDF.
engine::Result<std::string> html_to_pdf(const std::string& html, const PdfConfig& config = {});

}  // namespace bead::server
