// A person in the loop through a patient screen's WebSocket (docs/api.md "Patient screens"),
// with a raw WebSocket client and the real server: input frames push the simulated patient's
// hand, stopping them gives no push within 100 ms, bad frames, the rate limit and the token's
// scope are answered without changing anything else, and the socket's opening and end are
// session events.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';

import { startServer } from './lib/server.mjs';
import { createPatient, command, expectJson, sleep, waitForState } from './lib/bead.mjs';

// Held at the start by the robot for 20 s: a push shows as the measured interaction force.
const HELD_PLAN = {
  exercises: [{ kind: 'point_to_point', mode: 'passive', targets: [[0.12, 0, 0]], rest_s: 20, duration_s: 1.5 }],
};

let server;
let patient;

before(async () => {
  server = await startServer();
  patient = await createPatient(server, { display_name: 'Ada Screen', affected_side: 'right' });
});
after(async () => server && server.stop());

async function humanSession(patientModel = { kind: 'human' }) {
  const res = await server.post('/api/sessions', {
    patient_id: patient.id, plan: HELD_PLAN, patient_model: patientModel, pacing: 'realtime',
  });
  return expectJson(res, 201, 'POST /api/sessions (human)');
}

// A display of the session, its code exchanged for the screen's token.
async function screenToken(sessionId) {
  const created = expectJson(await server.post(`/api/sessions/${sessionId}/displays`, {}), 201, 'POST displays');
  const exchanged = await server.request('POST', '/api/displays/exchange', { json: { code: created.code }, auth: false });
  expectJson(exchanged, 200, 'POST /api/displays/exchange');
  const cookie = (exchanged.headers['set-cookie'] || []).join(';');
  const token = /bead_display=([^;]+)/.exec(cookie)?.[1] || created.token;
  return { display: created, token };
}

function openScreen(sessionId, token) {
  return server.openWs(`/ws/sessions/${sessionId}/patient`, { headers: { Authorization: `Bearer ${token}` } });
}

// Sends [0, fy, 0] at 100 Hz for `ms`.
async function push(ws, fy, ms, seq = { n: 0 }) {
  const end = Date.now() + ms;
  while (Date.now() < end) {
    ws.send({ type: 'input', seq: seq.n++, force_n: [0, fy, 0] });
    await sleep(10);
  }
}

// The largest |force_n[1]| in telemetry frames from message index `from` on.
function maxForceY(ws, from) {
  let max = 0;
  for (const m of ws.messages.slice(from)) {
    if (m.data.type !== 'telemetry') continue;
    for (const f of m.data.force_n) max = Math.max(max, Math.abs(f[1]));
  }
  return max;
}

test('input frames push the hand, and no input is no push within 100 ms', async () => {
  const s = await humanSession();
  await command(server, s.id, 'start');
  await waitForState(server, s.id, 'running');
  const { token } = await screenToken(s.id);
  const ws = await openScreen(s.id, token);
  const hello = await ws.waitFor((d) => d.type === 'hello', { what: 'the hello' });
  assert.equal(hello.data.session.id, s.id);
  for (const hidden of ['patient_model', 'notes', 'created_by_username', 'patient_id'])
    assert.ok(!(hidden in hello.data.session), `the screen's hello shows no ${hidden}`);

  const before = ws.messages.length;
  const sent = { n: 0 };
  await push(ws, 20, 1000, sent);
  const pushing = maxForceY(ws, before);
  assert.ok(pushing > 10, `held by the robot, the person's 20 N push shows on the handle (max |fy| ${pushing.toFixed(1)} N)`);
  // The telemetry names the input frames its ticks applied, in order, up to the last one sent.
  const last = sent.n - 1;
  await ws.waitFor((d) => d.type === 'telemetry' && d.input_seq === last, { from: before, what: `a telemetry frame with input_seq ${last}, the last sent` });
  const seqs = ws.messages.slice(before).filter((m) => m.data.type === 'telemetry' && 'input_seq' in m.data).map((m) => m.data.input_seq);
  assert.ok(seqs.length > 10, `telemetry frames carry input_seq (${seqs.length})`);
  assert.deepEqual(seqs, [...seqs].sort((a, b) => a - b), 'input_seq never goes back');
  const stopped = ws.messages.length;
  await sleep(600);
  // Skip the first 300 ms after the last frame: 100 ms until it is stale, then the arm settles.
  const settledFrom = ws.messages.findIndex((m, i) => i >= stopped && m.at >= ws.messages[stopped - 1].at + 300);
  assert.ok(settledFrom > 0, 'telemetry after the input stopped');
  const after = maxForceY(ws, settledFrom);
  assert.ok(after < 3, `no push once the input is stale (max |fy| ${after.toFixed(2)} N)`);
  const stale = ws.messages.slice(settledFrom).filter((m) => m.data.type === 'telemetry');
  assert.ok(stale.every((m) => !('input_seq' in m.data)), 'stale input is applied by no tick: no input_seq');
  // A ping is answered with its seq.
  const pingFrom = ws.messages.length;
  ws.send({ type: 'ping', seq: 4242 });
  const pong = await ws.waitFor((d) => d.type === 'pong', { from: pingFrom, what: 'the pong' });
  assert.equal(pong.data.seq, 4242);
  await ws.close();
  await command(server, s.id, 'stop');
  await waitForState(server, s.id, 'stopped');
  const events = expectJson(await server.get(`/api/sessions/${s.id}/events`), 200, 'GET events').events;
  assert.ok(events.some((e) => e.kind === 'input_connected'), 'the screen connecting is an event');
  assert.ok(events.some((e) => e.kind === 'input_ended'), 'and its end');
});

test('bad frames get an error frame and change nothing; the rate limit holds', async () => {
  const s = await humanSession();
  await command(server, s.id, 'start');
  await waitForState(server, s.id, 'running');
  const { token } = await screenToken(s.id);
  const ws = await openScreen(s.id, token);
  await ws.waitFor((d) => d.type === 'hello');
  const expectError = async (frame, code, field) => {
    const from = ws.messages.length;
    ws.socket.send(typeof frame === 'string' ? frame : JSON.stringify(frame));
    const got = await ws.waitFor((d) => d.type === 'error', { from, what: `an error frame for ${String(JSON.stringify(frame)).slice(0, 60)}` });
    assert.equal(got.data.code, code, JSON.stringify(got.data));
    if (field) assert.equal(got.data.field, field, JSON.stringify(got.data));
  };
  await expectError('{"type": "input", ', 'malformed_json');
  await expectError('{"type": "input", "seq": 1, "force_n": [0, 1e999, 0]}', 'malformed_json');
  await expectError({ type: 'input', seq: 1, force_n: [0, 'x', 0] }, 'invalid_field', 'force_n[1]');
  await expectError({ type: 'input', seq: 1, force_n: [0, 0] }, 'invalid_field', 'force_n');
  await expectError({ type: 'estop' }, 'invalid_field', 'type');
  await expectError({ type: 'input', seq: 1, force_n: [0, 0, 0], extra: 1 }, 'unknown_field', 'extra');
  await expectError({ type: 'input', seq: 1, force_n: [0, 0, 0], pad: 'x'.repeat(600) }, 'body_too_large');
  const from = ws.messages.length;
  for (let i = 0; i < 600; ++i) ws.send({ type: 'input', seq: i, force_n: [0, 0, 0] });
  const limited = await ws.waitFor((d) => d.type === 'error' && d.code === 'too_many_requests', { from, what: 'the rate limit' });
  assert.match(limited.data.message, /250/);
  // The robot is as it was: still running, and the E-STOP works.
  await command(server, s.id, 'estop');
  await waitForState(server, s.id, 'aborted');
  await ws.close();
});

test('only the session\'s screen sends input; a second screen takes over', async () => {
  const s = await humanSession();
  const other = await humanSession();
  await command(server, s.id, 'start');
  await waitForState(server, s.id, 'running');
  const first = await screenToken(s.id);
  // A display token of another session opens nothing here.
  const elsewhere = await screenToken(other.id);
  await assert.rejects(openScreen(s.id, elsewhere.token), (e) => e.statusCode === 404);
  // A therapist may watch the screen's socket, but not push.
  const therapist = await server.openWs(`/ws/sessions/${s.id}/patient`);
  await therapist.waitFor((d) => d.type === 'hello');
  therapist.send({ type: 'input', seq: 0, force_n: [0, 5, 0] });
  const refused = await therapist.waitFor((d) => d.type === 'error', { what: 'input refused to a therapist' });
  assert.equal(refused.data.code, 'forbidden');
  await therapist.close();

  const a = await openScreen(s.id, first.token);
  await a.waitFor((d) => d.type === 'hello');
  const second = await screenToken(s.id);
  const b = await openScreen(s.id, second.token);
  await b.waitFor((d) => d.type === 'hello');
  const taken = await a.waitFor((d) => d.type === 'error', { what: 'the first screen told it was taken over' });
  assert.equal(taken.data.code, 'conflict');
  await a.closed;
  await b.close();
  await command(server, s.id, 'stop');
});

test('a simulated patient takes no input, and a person needs realtime pacing', async () => {
  const res = await server.post('/api/sessions', {
    patient_id: patient.id, plan: HELD_PLAN, patient_model: { kind: 'human' }, pacing: 'fast',
  });
  assert.equal(res.status, 422);
  assert.equal(res.json.error.field, 'pacing');
  const simulated = await humanSession({ strength: 0.5 });
  await command(server, simulated.id, 'start');
  await waitForState(server, simulated.id, 'running');
  const { token } = await screenToken(simulated.id);
  const ws = await openScreen(simulated.id, token);
  await ws.waitFor((d) => d.type === 'hello');
  ws.send({ type: 'input', seq: 0, force_n: [0, 5, 0] });
  const refused = await ws.waitFor((d) => d.type === 'error', { what: 'input refused for a simulated patient' });
  assert.equal(refused.data.field, 'patient_model.kind');
  // The session's end ends its screens: the socket is told and closed, the display listed as ended.
  await command(server, simulated.id, 'stop');
  const ended = await ws.waitFor((d) => d.type === 'error' && d.code === 'unauthorized', { what: 'the screen told the session ended', timeoutMs: 5000 });
  assert.match(ended.data.message, /ended/);
  await ws.closed;
  const list = expectJson(await server.get(`/api/sessions/${simulated.id}/displays`), 200, 'GET displays').displays;
  assert.ok(list.length > 0 && list.every((d) => !d.active), `every display of an ended session is ended: ${JSON.stringify(list)}`);
});
