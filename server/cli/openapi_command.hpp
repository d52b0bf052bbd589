#pragma once

#include <ostream>

#include "server/cli/command.hpp"

namespace bead::server {

struct OpenApiOptions {};

// `bead openapi`: prints the OpenAPI description of the HTTP API on `out`, the document
// GET /api/openapi.json serves (docs/openapi.json with the plan schema put in), and a newline.
// Exit status 0.
int run_openapi(const OpenApiOptions& options, std::ostream& out);

Command add_openapi_command(CLI::App& bead);

}  // namespace bead::server
