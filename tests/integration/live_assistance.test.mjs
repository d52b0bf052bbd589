// The therapist's change of assistance during a session (docs/api.md "Live assistance"),
// through the real server: POST /api/sessions/{id}/assistance while a realtime session runs;
// the event says what was applied and who asked, the trial says it ran with it, the robot's
// force ramps (no step above 5 N between ticks), the rule's bounds hold, bad input and the wrong
// state are refused, and nothing else changes.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';

import { startServer } from './lib/server.mjs';
import { createPatient, createSession, command, waitForState, expectJson, expectError, getCsv, parseCsv, sleep } from './lib/bead.mjs';

// One long passive reach and back, a limp arm: the robot does all the work, with a firm spring.
const PLAN = {
  exercises: [{
    kind: 'point_to_point', mode: 'passive', targets: [[0.14, 0.06, 0]], return_to_start: true,
    duration_s: 4, rest_s: 0.5, stiffness_n_per_m: 3000,
  }],
};

const STIFF = { strength: 0, weight_support: 0, tone_ns_per_m: 50, seed: 3 };

let server;
let patient;

before(async () => {
  server = await startServer();
  patient = await createPatient(server);
});
after(async () => server && server.stop());

const setAssistance = (id, body) => server.post(`/api/sessions/${id}/assistance`, body);

test('a change during a reach: applied at once, ramped, recorded with who asked', async (t) => {
  // An arm whose weight the robot carries: it pushes hard, so a step would show.
  const s = await createSession(server, patient.id, { plan: PLAN, pacing: 'realtime', patientModel: STIFF });
  expectError(await setAssistance(s.id, { assistance: 0.5 }), 409, 'invalid_transition', undefined, 'before the start');
  await command(server, s.id, 'start');
  await waitForState(server, s.id, 'running');
  await sleep(1500); // into the first reach
  expectError(await setAssistance(s.id, { assistance: 1.5 }), 422, 'invalid_field', 'assistance', 'above 1');
  expectError(await setAssistance(s.id, { assistance: 'less' }), 422, 'invalid_field', 'assistance', 'not a number');
  expectError(await setAssistance(s.id, { assistance: 0.5, by: 'me' }), 422, 'unknown_field', 'by', 'an unknown field');
  const answer = expectJson(await setAssistance(s.id, { assistance: 0.3 }), 200, 'POST assistance');
  assert.deepEqual(answer, { session_id: s.id, assistance: 0.3 });
  await waitForState(server, s.id, 'completed', 30_000);

  const events = expectJson(await server.get(`/api/sessions/${s.id}/events`), 200, 'GET events').events;
  const changes = events.filter((e) => e.kind === 'assistance_changed');
  assert.equal(changes.length, 1, `one assistance_changed event: ${JSON.stringify(changes)}`);
  assert.equal(changes[0].value, 0.3);
  assert.equal(changes[0].by, 'admin', 'who asked');
  const trials = expectJson(await server.get(`/api/sessions/${s.id}/trials`), 200, 'GET trials').trials;
  assert.equal(trials[0].assistance, 0.3, 'the reach ended with the new assistance');
  assert.equal(trials[0].assistance_change, 'therapist');
  assert.equal(trials[1].assistance, 0.3, 'the way back runs with it too');

  // The robot's force around the change: no step above 5 N between ticks, and it did fall.
  const csv = parseCsv((await getCsv(server, s.id)).text);
  const at = changes[0].t_s;
  const force = (r) => [csv.num(r, 'cmd_fx_n'), csv.num(r, 'cmd_fy_n'), csv.num(r, 'cmd_fz_n')];
  const near = csv.rows.filter((r) => csv.num(r, 't_s') >= at - 0.2 && csv.num(r, 't_s') <= at + 0.8).map(force);
  assert.ok(near.length > 900, `telemetry around the change (${near.length} samples)`);
  let step = 0;
  for (let i = 1; i < near.length; i++) step = Math.max(step, Math.hypot(...near[i].map((v, k) => v - near[i - 1][k])));
  const size = (f) => Math.hypot(...f);
  t.diagnostic(`robot's force ${size(near[0]).toFixed(1)} N before the change, ${size(near.at(-1)).toFixed(1)} N 0.8 s after; largest step between ticks ${step.toFixed(3)} N`);
  assert.ok(step <= 5, `the largest change of the robot's force between ticks: ${step.toFixed(2)} N`);
  assert.ok(size(near[0]) > 5, `the robot was pushing before the change (${size(near[0]).toFixed(1)} N)`);
});

test('a rule\u2019s bounds hold, and the rule goes on from the therapist\u2019s value', async () => {
  const plan = {
    exercises: [{
      kind: 'point_to_point', mode: 'active_assisted', targets: [[0.12, 0, 0]], return_to_start: true,
      repetitions: 3, duration_s: 1.5, rest_s: 1, initiation_timeout_s: 2,
      adaptation: { kind: 'assist_as_needed', min_assistance: 0.5, max_assistance: 0.9 },
    }],
  };
  const s = await createSession(server, patient.id, { plan, pacing: 'realtime' });
  await command(server, s.id, 'start');
  await waitForState(server, s.id, 'running');
  expectJson(await setAssistance(s.id, { assistance: 0.1 }), 200, 'POST assistance below the rule');
  await sleep(1500); // into the first reach
  await command(server, s.id, 'stop');
  await waitForState(server, s.id, 'stopped');
  const events = expectJson(await server.get(`/api/sessions/${s.id}/events`), 200, 'GET events').events;
  const change = events.find((e) => e.kind === 'assistance_changed');
  assert.equal(change?.value, 0.5, `applied within the rule's bounds: ${JSON.stringify(change)}`);
  expectError(await setAssistance(s.id, { assistance: 0.5 }), 409, 'invalid_transition', undefined, 'after the stop');
  // "Continue plan" goes on with the assistance the session ended with.
  const next = expectJson(await server.post(`/api/sessions/${s.id}/continue`), 201, 'POST continue');
  assert.equal(next.plan.exercises[0].assistance, 0.5, 'the continued plan starts from the assistance it ended with');
});

test('the guidance stiffness changed during a reach: a share of the plan\u2019s, ramped, recorded with who asked', async (t) => {
  const s = await createSession(server, patient.id, { plan: PLAN, pacing: 'realtime', patientModel: STIFF });
  expectError(await setAssistance(s.id, { stiffness_scale: 0.5 }), 409, 'invalid_transition', undefined, 'before the start');
  await command(server, s.id, 'start');
  await waitForState(server, s.id, 'running');
  await sleep(1500); // into the first reach
  expectError(await setAssistance(s.id, { stiffness_scale: 1.2 }), 422, 'invalid_field', 'stiffness_scale', 'firmer than the plan');
  expectError(await setAssistance(s.id, { stiffness_scale: 0.05 }), 422, 'invalid_field', 'stiffness_scale', 'below a tenth');
  expectError(await setAssistance(s.id, {}), 422, 'missing_field', 'assistance', 'neither');
  const answer = expectJson(await setAssistance(s.id, { stiffness_scale: 0.2 }), 200, 'POST stiffness');
  assert.deepEqual(answer, { session_id: s.id, stiffness_scale: 0.2 });
  await waitForState(server, s.id, 'completed', 30_000);

  const events = expectJson(await server.get(`/api/sessions/${s.id}/events`), 200, 'GET events').events;
  const changes = events.filter((e) => e.kind === 'stiffness_changed');
  assert.equal(changes.length, 1, `one stiffness_changed event: ${JSON.stringify(changes)}`);
  assert.equal(changes[0].value, 600, 'a fifth of the planned 3000 N/m');
  assert.equal(changes[0].by, 'admin');
  assert.equal(events.filter((e) => e.kind === 'assistance_changed').length, 0, 'the assistance untouched');

  const csv = parseCsv((await getCsv(server, s.id)).text);
  const at = changes[0].t_s;
  const force = (r) => [csv.num(r, 'cmd_fx_n'), csv.num(r, 'cmd_fy_n'), csv.num(r, 'cmd_fz_n')];
  const near = csv.rows.filter((r) => csv.num(r, 't_s') >= at - 0.2 && csv.num(r, 't_s') <= at + 0.8).map(force);
  let step = 0;
  for (let i = 1; i < near.length; i++) step = Math.max(step, Math.hypot(...near[i].map((v, k) => v - near[i - 1][k])));
  t.diagnostic(`largest step of the robot's force between ticks around the stiffness change: ${step.toFixed(3)} N`);
  assert.ok(near.length > 900, `telemetry around the change (${near.length} samples)`);
  assert.ok(step <= 5, `the largest change of the robot's force between ticks: ${step.toFixed(2)} N`);
});
