// The page around a printable report: A4-friendly CSS, title, the generated-at footer.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

namespace bead::server {

// A complete HTML document (UTF-8, no script, every style inline) with `body_html` inside;
// `title_html` is escaped already, like the body.
std::string report_page(std::string_view title_html, const std::string& body_html);

// An HTML table: `header` cells and rows of cells, already escaped.
std::string html_table(const std::vector<std::string>& header,
                       const std::vector<std::vector<std::string>>& rows,
                       std::string_view css_class = "");

// A JSON value for a table cell (escaped): numbers with `decimals`, null as an en dash,
// booleans as yes/no.
std::string cell_text(const nlohmann::json& value, int decimals = 3);

}  // namespace bead::server
