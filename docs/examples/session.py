#!/usr/bin/env python3
"""A whole session with the Bead API (docs/api.md, docs/openapi.json), Python 3 standard library.

Logs in, creates a patient, creates a session of the demo plan in fast pacing, starts it,
follows it until it has completed, streams its telemetry and writes its export.

    BEAD_URL=http://127.0.0.1:8080 BEAD_USERNAME=admin BEAD_PASSWORD=... python3 session.py

BEAD_OUT is the directory the export is written to (default: the current one). For https with
a certificate of your own, point SSL_CERT_FILE at it.

Telemetry: the standard library has no WebSocket client, so this example does not open the
live view (/ws/sessions/{id}, 50 frames a second while a session runs). It follows the session
by polling GET /api/sessions/{id} and, once the session has ended, streams its telemetry
(one CSV row per control tick) over HTTP, reading the chunked response line by line. With a
WebSocket library (e.g. `websockets`) a client gets the same samples live.
"""
import json
import os
import shutil
import sys
import time
import urllib.error
import urllib.request

BASE = os.environ.get("BEAD_URL", "http://127.0.0.1:8080").rstrip("/")
OUT = os.environ.get("BEAD_OUT", ".")
token = None


def call(method, path, body=None):
    """One request; returns the parsed JSON answer, or exits naming the error."""
    request = urllib.request.Request(BASE + path, method=method)
    if body is not None:
        request.data = json.dumps(body).encode()
        request.add_header("Content-Type", "application/json")
    if token:
        request.add_header("Authorization", "Bearer " + token)
    try:
        with urllib.request.urlopen(request, timeout=30) as response:
            return json.load(response)
    except urllib.error.HTTPError as e:
        error = json.load(e).get("error", {})  # {"error": {"code", "message", "field"?}}
        sys.exit(f"{method} {path}: {e.code} {error.get('code')}: {error.get('message')}")


def open_stream(path):
    """A GET whose answer is read as it arrives (a CSV or an export, streamed by the server)."""
    request = urllib.request.Request(BASE + path)
    request.add_header("Authorization", "Bearer " + token)
    return urllib.request.urlopen(request, timeout=30)


# Log in: the token goes with every further request.
login = call("POST", "/api/auth/login",
             {"username": os.environ["BEAD_USERNAME"], "password": os.environ["BEAD_PASSWORD"]})
token = login["token"]
print(f"logged in as {login['user']['username']} ({login['user']['role']})")

patient = call("POST", "/api/patients", {"display_name": "P-EXAMPLE", "affected_side": "left"})
demo = call("GET", "/api/demo-plan")  # {"plan": ..., "patient_model": ...}
session = call("POST", "/api/sessions", {"patient_id": patient["id"], "plan": demo["plan"],
                                         "patient_model": demo["patient_model"], "pacing": "fast"})
sid = session["id"]
print(f"patient {patient['id']}, session {sid}: {session['trials_total']} trials, "
      f"{session['duration_s']} s nominal")

call("POST", f"/api/sessions/{sid}/start")
while session["state"] not in ("completed", "stopped", "aborted", "interrupted"):
    time.sleep(0.2)
    session = call("GET", f"/api/sessions/{sid}")
    print(f"  {session['state']}: t = {session['t_s']:.2f} s, "
          f"{session['trials_completed']}/{session['trials_total']} trials")
if session["state"] != "completed":
    sys.exit(f"session {sid} ended {session['state']}")

# Stream the telemetry: the first row is the header, then one row per control tick.
with open_stream(f"/api/sessions/{sid}/telemetry?format=csv") as response:
    columns = response.readline().decode().strip().split(",")
    v = [columns.index(c) for c in ("vx_m_per_s", "vy_m_per_s", "vz_m_per_s")]
    rows, peak = 0, 0.0
    for line in response:
        cells = line.decode().split(",")
        rows += 1
        peak = max(peak, sum(float(cells[i] or 0) ** 2 for i in v) ** 0.5)
print(f"telemetry: {rows} samples, peak hand speed {peak:.3f} m/s")

# The export, streamed to a file: the session, patient, trials, events and telemetry in one
# JSON document.
path = os.path.join(OUT, f"session-{sid}.json")
with open_stream(f"/api/sessions/{sid}/export?format=json") as response, open(path, "wb") as f:
    shutil.copyfileobj(response, f)
with open(path) as f:
    export = json.load(f)
print(f"export: {path}, {len(export['trials'])} trials, "
      f"{len(export['telemetry']['samples'])} samples")

call("POST", "/api/auth/logout")
