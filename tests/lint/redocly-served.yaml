# The rules for the description as served (GET /api/openapi.json, `bead openapi`): those of the
# repository's redocly.yaml (repeated here: a config another extends may not set `telemetry`),
# and two more off, for the plan schema the server puts in as components.schemas.Plan
# (server/json/plan_schema_document.cpp), which they misread:
telemetry: off
extends:
  - recommended-strict
rules:
  info-license: off
  operation-2xx-response: off
  no-unused-components: off
  # A passive exercise may leave out `mode` (its default): the rule takes that for an overlap
  # of the passive variant of $defs.exercise's oneOf with the other modes', which require it.
  no-illogical-composition-keywords: off
  # A superposition's oneOf of `parts` or `switch_at_s` with `new_target` requires properties
  # that the variant around it defines; the rule looks only inside the oneOf's entries.
  no-required-schema-properties-undefined: off
