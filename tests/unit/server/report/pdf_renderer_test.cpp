#include "server/report/pdf_renderer.hpp"

#include <gtest/gtest.h>

namespace bead::server {
namespace {

// Debian's chromium, as scripts/setup installs it: a real PDF, not a stand-in.
TEST(PdfRenderer, PrintsHtmlWithChromium) {
  auto pdf = html_to_pdf(
      "<!DOCTYPE html><html><body><h1>Report</h1><svg width=\"100\" height=\"50\">"
      "<polyline points=\"0,0 100,50\" stroke=\"black\"/></svg></body></html>");
  ASSERT_TRUE(pdf.ok()) << pdf.error().message;
  EXPECT_EQ(pdf->rfind("%PDF-", 0), 0u);
  EXPECT_GT(pdf->size(), 1000u);
  EXPECT_NE(pdf->find("%%EOF"), std::string::npos);
}

TEST(PdfRenderer, AMissingBrowserIsAClearError) {
  PdfConfig config;
  config.chromium = "no-such-browser-for-bead";
  auto pdf = html_to_pdf("<p>x</p>", config);
  ASSERT_FALSE(pdf.ok());
  EXPECT_EQ(pdf.error().code, "pdf_unavailable");
  EXPECT_NE(pdf.error().message.find("no-such-browser-for-bead"), std::string::npos);
}

}  // namespace
}  // namespace bead::server
