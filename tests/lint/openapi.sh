#!/usr/bin/env bash
# Lints the API's description with Redocly CLI (web/node_modules, from web/package-lock.json):
# docs/openapi.json with the repository's redocly.yaml, and the document the server serves
# (`bead openapi`: docs/openapi.json with the plan schema put in) with tests/lint/redocly-served.yaml.
# Usage: openapi.sh SOURCE_DIR BEAD_BIN OUT_DIR
set -euo pipefail
src=$1 bead=$2 out=$3
redocly=$src/web/node_modules/.bin/redocly
if [[ ! -x $redocly ]]; then
  echo "openapi.sh: $redocly is missing: run scripts/setup (npm ci in web/)" >&2
  exit 1
fi
export REDOCLY_TELEMETRY=off REDOCLY_SUPPRESS_UPDATE_NOTICE=true NO_COLOR=1
mkdir -p "$out"
"$bead" openapi >"$out/openapi.served.json"
cd "$src"
"$redocly" lint --format=stylish --config redocly.yaml docs/openapi.json
"$redocly" lint --format=stylish --config tests/lint/redocly-served.yaml "$out/openapi.served.json"
