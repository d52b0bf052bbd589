#!/usr/bin/env bash
# The server's rooms and their arrows (docs/architecture.md "Layout and dependency direction"):
# a room may include only itself and the rooms listed after it. Prints every include against
# the arrows and fails if there is one.
cd "${1:-.}"
declare -A allowed=(
  [http]="http"
  [json]="json http"
  [live]="live json http"
  [auth]="auth json http"
  [report]="report json http"
  [api]="api report auth live json http"
  [cli]="cli api report auth live json http"
)
bad=0
for r in "${!allowed[@]}"; do
  for f in server/$r/*; do
    for inc in $(grep -o '#include "server/[a-z]*/' "$f" | sed 's#.*server/##;s#/##'); do
      [[ " ${allowed[$r]} " == *" $inc "* ]] || { echo "$f -> $inc"; bad=1; }
    done
  done
done
exit $bad
