// The OpenAPI 3.1 description of the HTTP API (docs/openapi.json, built into the binary), served
// at GET /api/openapi.json and printed by `bead openapi`.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

namespace bead::server {

// docs/openapi.json as it was when the binary was built (cmake/embed_file.cmake).
std::string_view openapi_source_text();

// The plan schema (plan_json_schema(), GET /api/schema/plan) as a schema inside the description:
// without `$schema` and `$id`, its references into its own `$defs` pointing to
// `#/components/schemas/Plan/$defs/...`.
nlohmann::ordered_json plan_schema_for_openapi();

// docs/openapi.json with components.schemas.Plan, a placeholder there, replaced by
// plan_schema_for_openapi(): the plan is written once, in the field table of plan_schema.cpp.
const nlohmann::ordered_json& openapi_document();

// openapi_document() as served: compact JSON.
const std::string& openapi_document_text();

}  // namespace bead::server
