#include "server/json/openapi_document.hpp"

#include "server/json/plan_schema.hpp"

namespace bead::server {
namespace {

using OrderedJson = nlohmann::ordered_json;

constexpr std::string_view kOwnDefs = "#/$defs/";
constexpr std::string_view kPlanDefs = "#/components/schemas/Plan/$defs/";

void point_refs_into_components(OrderedJson& node) {
  if (node.is_array()) {
    for (auto& item : node) point_refs_into_components(item);
    return;
  }
  if (!node.is_object()) return;
  for (auto& [key, value] : node.items()) {
    if (key == "$ref" && value.is_string()) {
      const std::string ref = value.get<std::string>();
      if (ref.starts_with(kOwnDefs)) value = std::string(kPlanDefs) + ref.substr(kOwnDefs.size());
    } else {
      point_refs_into_components(value);
    }
  }
}

OrderedJson build_document() {
  OrderedJson doc = OrderedJson::parse(openapi_source_text());
  doc.at("components").at("schemas").at("Plan") = plan_schema_for_openapi();
  return doc;
}

}  // namespace

OrderedJson plan_schema_for_openapi() {
  OrderedJson schema = plan_json_schema();
  // Its own document's keywords: inside the description, the document is the description.
  schema.erase("$schema");
  schema.erase("$id");
  point_refs_into_components(schema);
  return schema;
}

const OrderedJson& openapi_document() {
  static const OrderedJson document = build_document();
  return document;
}

const std::string& openapi_document_text() {
  static const std::string text = openapi_document().dump();
  return text;
}

}  // namespace bead::server
