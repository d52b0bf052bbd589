# Redocly CLI (web/package.json) lints docs/openapi.json: `ctest -R lint.openapi`, or
#   npx --prefix web redocly lint docs/openapi.json
# The recommended rules, every one an error (recommended-strict), but for three, off here:
telemetry: off
extends:
  - recommended-strict
rules:
  # Bead names no license yet (the repository has no LICENSE file); add info.license with one.
  info-license: off
  # The one operation without a 2XX response is the WebSocket upgrade, GET /ws/sessions/{id},
  # whose success is 101 Switching Protocols. tests/integration/openapi_routes.test.mjs checks
  # that every other operation has a 2XX response.
  operation-2xx-response: off
  # The WebSocket's frames (components.schemas.Ws*) and the responses any request may get
  # (components.responses.MethodNotAllowed, HeaderTooLarge) are referenced from the extensions
  # x-websocket and x-bead-any-request, which this rule does not read.
  # tests/integration/openapi_routes.test.mjs checks instead that every component is referenced.
  no-unused-components: off
