#!/usr/bin/env bash
# The Debian package as IT installs it (ctest package.deb): builds bead_<version>_amd64.deb with
# CPack in the build directory, checks its metadata, lintian (no errors), the systemd unit
# (systemd-analyze verify) and that the binary is stripped with its symbols in the -dbgsym
# package; then unpacks it into a throwaway root (dpkg -x, nothing installed on this machine)
# and runs the packaged binary with the packaged /etc/bead/bead.conf, its database pointed into
# that root: /healthz, the dashboard, a login; and an upgrade: a database written by an older
# Bead (schema version 2) is migrated in place and keeps its patient.
# Usage: tests/package/deb_test.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
BUILD=$(realpath "$1")
SRC=$(realpath "$2")
tmp=$(mktemp -d /tmp/bead-deb-test-XXXXXX)
pid=""
cleanup() {
  [[ -n $pid ]] && kill "$pid" 2>/dev/null && wait "$pid" 2>/dev/null || true
  rm -rf "$tmp"
}
trap cleanup EXIT
[[ -n ${KEEP:-} ]] && trap - EXIT
fail() { echo "deb_test: $*" >&2; exit 1; }

version=$(sed -n 's/^CMAKE_PROJECT_VERSION:STATIC=//p' "$BUILD/CMakeCache.txt")
[[ -n $version ]] || fail "no project version in $BUILD/CMakeCache.txt"
(cd "$BUILD" && cpack -G DEB -B "$tmp/out" >"$tmp/cpack.log" 2>&1) || { cat "$tmp/cpack.log" >&2; fail "cpack failed"; }
deb=$tmp/out/bead_${version}_amd64.deb
ddeb=$tmp/out/bead-dbgsym_${version}_amd64.ddeb
[[ -f $deb ]] || fail "no $deb (cpack made: $(ls "$tmp/out"))"
echo "deb_test: $(basename "$deb"), $(du -h "$deb" | cut -f1)"

# --- metadata: the runtime libraries found by dpkg-shlibdeps, chromium recommended
field() { dpkg-deb -f "$deb" "$1"; }
depends=$(field Depends)
for lib in libode libsqlite3 libsodium libssl libstdc++6 libc6 adduser; do
  [[ $depends == *"$lib"* ]] || fail "Depends lacks $lib: $depends"
done
[[ $(field Recommends) == *chromium* ]] || fail "Recommends lacks chromium: $(field Recommends)"
dpkg-deb -c "$deb" >"$tmp/contents"
for path in ./usr/bin/bead ./usr/share/bead/web/index.html ./usr/share/bead/web/vendor/uPlot.esm.js \
  ./etc/bead/bead.conf ./lib/systemd/system/bead.service ./usr/share/doc/bead/copyright; do
  grep -q " $path\$" "$tmp/contents" || fail "the package lacks $path"
done
dpkg-deb -e "$deb" "$tmp/control"
grep -qx /etc/bead/bead.conf "$tmp/control/conffiles" || fail "bead.conf is not a conffile"

if command -v lintian >/dev/null; then
  lintian --fail-on error --tag-display-limit 0 "$deb" >"$tmp/lintian.log" 2>&1 ||
    { cat "$tmp/lintian.log" >&2; fail "lintian reports errors"; }
  echo "deb_test: lintian: $(grep -c '^E:' "$tmp/lintian.log" || true) errors, $(grep -c '^W:' "$tmp/lintian.log" || true) warnings"
fi

root=$tmp/root
dpkg -x "$deb" "$root"
bin=$root/usr/bin/bead
"$bin" --version | grep -qx "bead $version" || fail "bead --version: $("$bin" --version)"
sections=$(readelf -S "$bin")
if grep -q '\.debug_info' <<<"$sections"; then fail "the packaged binary is not stripped"; fi
[[ -f $ddeb ]] || fail "no debug symbols package $ddeb"
ddeb_files=$(dpkg-deb -c "$ddeb")
grep -q '/usr/lib/debug/.build-id/.*\.debug$' <<<"$ddeb_files" || fail "$ddeb holds no .debug file"
echo "deb_test: binary $(du -h "$bin" | cut -f1) stripped; symbols in $(basename "$ddeb")"

# --- the unit: systemd's own check, on the unpacked root
if command -v systemd-analyze >/dev/null; then
  # The units it names (multi-user.target, network-online.target, ...) are the machine's.
  cp -an /lib/systemd/system/. "$root/lib/systemd/system/"
  systemd-analyze verify --root="$root" /lib/systemd/system/bead.service >"$tmp/verify.log" 2>&1 ||
    { cat "$tmp/verify.log" >&2; fail "systemd-analyze verify"; }
fi

# --- run it: the packaged config, its paths pointed into the throwaway root
conf=$root/etc/bead/bead.conf
grep -q '^db = "/var/lib/bead/bead.db"$' "$conf" || fail "bead.conf does not set the database in /var/lib/bead"
for option in port bind io-threads control-workers max-exports storage-fault-after-seconds tls-cert; do
  grep -q "^#\? \?$option =" "$conf" || fail "bead.conf does not document --$option"
done
mkdir -p "$tmp/data"
sqlite3 "$tmp/data/bead.db" <"$SRC/tests/fixtures/schema_v2.sql"
[[ $(sqlite3 "$tmp/data/bead.db" 'PRAGMA user_version') == 2 ]] || fail "the old database is not at schema 2"
# No --web-root: the binary finds the dashboard beside it (<root>/usr/share/bead/web).
"$bin" serve --config "$conf" --db "$tmp/data/bead.db" --port 0 --control-workers 1 >"$tmp/serve.log" 2>&1 &
pid=$!
for _ in $(seq 100); do grep -q 'listening on http' "$tmp/serve.log" && break; sleep 0.1; done
port=$(grep -o 'listening on http://127.0.0.1:[0-9]*' "$tmp/serve.log" | head -1 | sed 's/.*://')
password=$(grep -o 'with password [^ ]*' "$tmp/serve.log" | head -1 | cut -d' ' -f3)
[[ -n $port && -n $password ]] || { cat "$tmp/serve.log" >&2; fail "the packaged bead serve did not start"; }
base=http://127.0.0.1:$port
[[ $(curl -s -o /dev/null -w '%{http_code}' "$base/healthz") == 200 ]] || fail "/healthz"
# Read whole before matching: `grep -q` stops at the first match, and under pipefail the curl
# it cut off (SIGPIPE) would fail the check.
page=$(curl -sf "$base/") || fail "GET / of the packaged server"
grep -q '<title>' <<<"$page" || fail "the dashboard is not served from the package's web root"
token=$(curl -sf -H 'Content-Type: application/json' \
  -d "{\"username\":\"admin\",\"password\":\"$password\"}" "$base/api/auth/login" |
  node -e 'let s="";process.stdin.on("data",d=>s+=d).on("end",()=>console.log(JSON.parse(s).token))') ||
  fail "login"
patients=$(curl -sf -H "Authorization: Bearer $token" "$base/api/patients") || fail "GET /api/patients"
grep -q 'FIXTURE-V2 Jansen' <<<"$patients" ||
  fail "the patient of the old database is not listed after the upgrade"
latest=$(sqlite3 "$tmp/data/bead.db" 'PRAGMA user_version')
((latest > 2)) || fail "the database was not migrated (user_version $latest)"
kill -TERM "$pid"
rc=0
wait "$pid" || rc=$?
pid=""
((rc == 0)) || { cat "$tmp/serve.log" >&2; fail "bead serve exited $rc on SIGTERM"; }
echo "deb_test: served, logged in, migrated schema 2 -> $latest keeping its patient, stopped cleanly"
