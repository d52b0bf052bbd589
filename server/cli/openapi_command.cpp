#include "server/cli/openapi_command.hpp"

#include <iostream>

#include "server/json/openapi_document.hpp"

namespace bead::server {

int run_openapi(const OpenApiOptions&, std::ostream& out) {
  out << openapi_document_text() << '\n';
  out.flush();
  return out ? 0 : 1;
}

Command add_openapi_command(CLI::App& bead) {
  return make_command<OpenApiOptions>(
      bead, "openapi",
      "Print the OpenAPI 3.1 description of the HTTP API (what GET /api/openapi.json serves)",
      [](CLI::App&, OpenApiOptions&) {},
      [](const OpenApiOptions& o) { return run_openapi(o, std::cout); });
}

}  // namespace bead::server
