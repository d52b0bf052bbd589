#!/usr/bin/env bash
# A whole session with the Bead API (docs/api.md, docs/openapi.json) with curl and jq: logs in,
# creates a patient, creates a session of the demo plan in fast pacing, starts it, follows it
# until it has completed, streams its telemetry and downloads its export.
#
#   BEAD_URL=http://127.0.0.1:8080 BEAD_USERNAME=admin BEAD_PASSWORD=... bash session.sh
#
# BEAD_OUT is the directory the export is written to (default: the current one); for https with
# a certificate of your own, point CURL_CA_BUNDLE at it. The password and the token never go on
# a command line (where `ps` shows them): jq reads the password from the environment and curl
# the token from a file (`-H @file`).
#
# Telemetry: curl has no WebSocket client, so the script does not open the live view
# (/ws/sessions/{id}, 50 frames a second while a session runs). It follows the session by
# polling GET /api/sessions/{id} and, once it has ended, streams its telemetry (one CSV row per
# control tick) through awk as it arrives.
set -euo pipefail
BEAD_URL=${BEAD_URL:-http://127.0.0.1:8080}
: "${BEAD_USERNAME:?set BEAD_USERNAME}" "${BEAD_PASSWORD:?set BEAD_PASSWORD}"
out=${BEAD_OUT:-.}
command -v jq >/dev/null || { echo "session.sh needs jq (apt-get install jq)" >&2; exit 1; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# api METHOD PATH [BODY]: the JSON answer on stdout; an error answer stops the script, naming its
# code and message ({"error": {"code", "message", "field"?}}). BODY is JSON, or @FILE.
api() {
  local args=(-sS -X "$1" -o "$tmp/answer" -w '%{http_code}')
  [[ -f $tmp/auth ]] && args+=(-H @"$tmp/auth")
  [[ $# -ge 3 ]] && args+=(-H 'Content-Type: application/json' --data-binary "$3")
  local status
  status=$(curl "${args[@]}" "$BEAD_URL$2")
  if [[ $status != 2?? ]]; then
    echo "$1 $2: $status $(jq -r '.error | "\(.code): \(.message)"' "$tmp/answer" 2>/dev/null)" >&2
    exit 1
  fi
  cat "$tmp/answer"
}

# Log in; the token goes with every further request.
jq -n '{username: env.BEAD_USERNAME, password: env.BEAD_PASSWORD}' >"$tmp/login.json"
login=$(api POST /api/auth/login @"$tmp/login.json")
printf 'Authorization: Bearer %s\n' "$(jq -r .token <<<"$login")" >"$tmp/auth"
jq -r '"logged in as \(.user.username) (\(.user.role))"' <<<"$login"

pid=$(api POST /api/patients '{"display_name": "P-EXAMPLE", "affected_side": "left"}' | jq .id)
demo=$(api GET /api/demo-plan) # {"plan": ..., "patient_model": ...}
new_session=$(jq -c --argjson p "$pid" '{patient_id: $p, plan, patient_model, pacing: "fast"}' <<<"$demo")
session=$(api POST /api/sessions "$new_session")
sid=$(jq .id <<<"$session")
jq -r --argjson p "$pid" '"patient \($p), session \(.id): \(.trials_total) trials, \(.duration_s) s nominal"' <<<"$session"

api POST "/api/sessions/$sid/start" >/dev/null
state=running
until [[ $state =~ ^(completed|stopped|aborted|interrupted)$ ]]; do
  sleep 0.2
  session=$(api GET "/api/sessions/$sid")
  state=$(jq -r .state <<<"$session")
  jq -r '"  \(.state): t = \(.t_s) s, \(.trials_completed)/\(.trials_total) trials"' <<<"$session"
done
[[ $state == completed ]] || { echo "session $sid ended $state" >&2; exit 1; }

# Stream the telemetry: a header row, then one row per tick (columns 5-7: the hand's velocity).
curl -sS --fail -H @"$tmp/auth" "$BEAD_URL/api/sessions/$sid/telemetry?format=csv" |
  awk -F, 'NR > 1 { s = sqrt($5 * $5 + $6 * $6 + $7 * $7); if (s > peak) peak = s }
           END { printf "telemetry: %d samples, peak hand speed %.3f m/s\n", NR - 1, peak }'

# The export, streamed to a file: session, patient, trials, events and telemetry in one document.
file="$out/session-$sid.json"
curl -sS --fail -H @"$tmp/auth" -o "$file" "$BEAD_URL/api/sessions/$sid/export?format=json"
jq -r --arg f "$file" '"export: \($f), \(.trials | length) trials, \(.telemetry.samples | length) samples"' "$file"

api POST /api/auth/logout >/dev/null
