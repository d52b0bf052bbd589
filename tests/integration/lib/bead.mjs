// Shared fixtures and helpers for the integration suites: the demo plan, creating patients and
// sessions, waiting for a state, parsing the telemetry CSV.
import assert from 'node:assert/strict';
import { spawnSync } from 'node:child_process';
import crypto from 'node:crypto';
import fs from 'node:fs';

import { requiredEnv } from './server.mjs';

export const DEMO_PLAN = Object.freeze({
  exercises: [
    {
      kind: 'point_to_point',
      mode: 'passive',
      targets: [
        [0.12, 0, 0],
        [0, 0.1, 0.05],
      ],
      return_to_start: true,
      duration_s: 1.5,
      repetitions: 2,
    },
  ],
});

export const LIMP = Object.freeze({ strength: 0, seed: 7 });

// The header documented in docs/api.md ("telemetry?format=csv").
export const CSV_HEADER =
  't_s,x_m,y_m,z_m,vx_m_per_s,vy_m_per_s,vz_m_per_s,fx_n,fy_n,fz_n,bead_x_m,bead_y_m,bead_z_m,' +
  'cmd_fx_n,cmd_fy_n,cmd_fz_n,trial_index,state,safety_flags';

export const TERMINAL_STATES = ['completed', 'stopped', 'aborted', 'interrupted'];

export const clone = (v) => JSON.parse(JSON.stringify(v));
export const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
export const sha256 = (buf) => crypto.createHash('sha256').update(buf).digest('hex');

export function describeResponse(res) {
  return `HTTP ${res.status} ${res.text.length > 400 ? res.text.slice(0, 400) + '…' : res.text}`;
}

// Asserts the status and that the body is JSON; returns the parsed body.
export function expectJson(res, status, what) {
  assert.equal(res.status, status, `${what}: expected HTTP ${status}, got ${describeResponse(res)}`);
  assert.ok(res.json !== undefined, `${what}: expected a JSON body, got ${JSON.stringify(res.text.slice(0, 200))}`);
  const ct = res.headers['content-type'] ?? '';
  assert.match(ct, /^application\/json/, `${what}: expected Content-Type application/json, got "${ct}"`);
  return res.json;
}

// Asserts the documented error shape {"error": {"code", "message", "field"?}}.
export function expectError(res, status, code, field, what) {
  const body = expectJson(res, status, what);
  assert.ok(body && typeof body.error === 'object' && body.error !== null,
            `${what}: expected a body {"error": {...}}, got ${res.text.slice(0, 300)}`);
  const err = body.error;
  if (code !== undefined) {
    const codes = Array.isArray(code) ? code : [code];
    assert.ok(codes.includes(err.code), `${what}: expected error.code ${codes.join(' or ')}, got ${JSON.stringify(err.code)}`);
  }
  assert.equal(typeof err.message, 'string', `${what}: expected error.message to be a string, got ${JSON.stringify(err.message)}`);
  assert.ok(err.message.length > 0, `${what}: expected a non-empty error.message`);
  if (field !== undefined) {
    assert.equal(err.field, field, `${what}: expected error.field "${field}", got ${JSON.stringify(err.field)}`);
  }
  return err;
}

export async function createPatient(server, body = { display_name: 'P-014', birth_year: 1958, affected_side: 'left' }) {
  const res = await server.post('/api/patients', body);
  return expectJson(res, 201, `POST /api/patients ${JSON.stringify(body)}`);
}

export async function createSession(server, patientId, { pacing = 'fast', plan = DEMO_PLAN, patientModel = LIMP } = {}) {
  const body = { patient_id: patientId, plan, patient_model: patientModel, pacing };
  const res = await server.post('/api/sessions', body);
  return expectJson(res, 201, `POST /api/sessions (${pacing})`);
}

export async function command(server, id, cmd, expectStatus = 200) {
  const res = await server.request('POST', `/api/sessions/${id}/${cmd}`);
  return expectJson(res, expectStatus, `POST /api/sessions/${id}/${cmd}`);
}

export async function getSession(server, id) {
  return expectJson(await server.get(`/api/sessions/${id}`), 200, `GET /api/sessions/${id}`);
}

// Polls GET /api/sessions/{id} until its state is one of `states`; fails after timeoutMs, or
// early if the session reaches another terminal state.
export async function waitForState(server, id, states, timeoutMs = 30_000) {
  const wanted = Array.isArray(states) ? states : [states];
  const deadline = Date.now() + timeoutMs;
  let last;
  for (;;) {
    last = await getSession(server, id);
    if (wanted.includes(last.state)) return last;
    if (TERMINAL_STATES.includes(last.state)) {
      assert.fail(`session ${id}: expected state ${wanted.join('|')}, but it ended as "${last.state}"`);
    }
    if (Date.now() > deadline) {
      assert.fail(`session ${id}: expected state ${wanted.join('|')} within ${timeoutMs} ms, ` +
                  `still "${last.state}" at t_s=${last.t_s}`);
    }
    await sleep(50);
  }
}

export async function getCsv(server, id) {
  const res = await server.get(`/api/sessions/${id}/telemetry?format=csv`);
  assert.equal(res.status, 200, `GET telemetry?format=csv of session ${id}: expected 200, got ${describeResponse(res)}`);
  const ct = res.headers['content-type'] ?? '';
  assert.match(ct, /^text\/csv/, `telemetry: expected Content-Type text/csv, got "${ct}"`);
  return res;
}

// Parses the telemetry CSV into {header, columns, rows (arrays of strings), col(name) -> index}.
export function parseCsv(text) {
  const lines = text.split(/\r?\n/);
  while (lines.length && lines[lines.length - 1] === '') lines.pop();
  assert.ok(lines.length >= 1, 'telemetry CSV: expected at least a header row, got an empty body');
  const header = lines[0];
  const columns = header.split(',');
  const rows = lines.slice(1).map((l) => l.split(','));
  rows.forEach((r, i) => {
    if (r.length !== columns.length) {
      assert.fail(`telemetry CSV row ${i + 1}: expected ${columns.length} fields like the header, got ${r.length}: "${lines[i + 1]}"`);
    }
  });
  const col = (name) => {
    const i = columns.indexOf(name);
    assert.ok(i >= 0, `telemetry CSV: expected a column "${name}" in the header "${header}"`);
    return i;
  };
  const num = (row, name) => Number(row[col(name)]);
  return { header, columns, rows, col, num };
}

export const norm = (v) => Math.hypot(...v);
export const dist = (a, b) => Math.hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);

// Waits until a finished session's stored record stops changing: GET session, its trials and
// its telemetry size read the same twice 300 ms apart. For test set-ups that must not depend
// on how soon after the state change the rest is written (sessions.test.mjs checks that).
export async function waitForSettled(server, id, timeoutMs = 15_000) {
  const read = async () => {
    const s = await getSession(server, id);
    const trials = (await server.get(`/api/sessions/${id}/trials`)).text;
    const csv = (await server.get(`/api/sessions/${id}/telemetry?format=csv`)).text.length;
    return JSON.stringify([s, trials, csv]);
  };
  const deadline = Date.now() + timeoutMs;
  let prev = await read();
  for (;;) {
    await sleep(300);
    const cur = await read();
    if (cur === prev) return JSON.parse(cur)[0];
    if (Date.now() > deadline) assert.fail(`session ${id}: expected its stored record to settle within ${timeoutMs} ms`);
    prev = cur;
  }
}

// Runs the bead binary (BEAD_BIN) with `args` and `input` on stdin: {status, signal, stdout, stderr}.
export function runBead(args, input = '') {
  const bin = requiredEnv('BEAD_BIN');
  assert.ok(fs.existsSync(bin), `BEAD_BIN=${bin} does not exist: build the bead target first`);
  const r = spawnSync(bin, args, { input, encoding: 'utf8', timeout: 120_000, maxBuffer: 1 << 28 });
  // A command may end without reading its input (a refusal): writing it then fails with EPIPE,
  // and what the command answered still counts.
  const unread = r.error?.code === 'EPIPE' && typeof r.status === 'number';
  if (!unread) assert.equal(r.error, undefined, `running ${bin} ${args.join(' ')}: ${r.error}`);
  return { status: r.status, signal: r.signal, stdout: r.stdout, stderr: r.stderr };
}
