// Therapy fitted to the patient through the real server (docs/api.md "Reach calibration",
// "Plans relative to the patient", "Exercise library"): the calibration exercise run by simulated
// patients with a healthy and a short reach gives a large and a small workspace; a plan whose
// places are shares of that reach resolves inside it and is stored resolved; a plan made for the
// right arm runs mirrored for a patient whose left arm is affected; places beyond the calibrated
// reach are warned of and beyond the robot's refused; bad calibrations are refused with what to
// do; presets are listed by goal with their pictures, shipped ones read-only and a therapist's
// own versioned and private.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';

import { startServer } from './lib/server.mjs';
import { createPatient, createSession, command, waitForState, expectJson, expectError } from './lib/bead.mjs';

let server;
let right;  // a patient whose right arm is affected
let left;   // and one whose left arm is
const reach = {};  // 'healthy' | 'short' → the calibration's workspace

before(async () => {
  server = await startServer();
  right = await createPatient(server, { display_name: 'Right arm', affected_side: 'right' });
  left = await createPatient(server, { display_name: 'Left arm', affected_side: 'left' });
});
after(async () => server && server.stop());

const RELATIVE = {
  arm: 'right',
  exercises: [{
    kind: 'point_to_point', mode: 'active_assisted', start: { reach_percent: 0 },
    targets: [{ reach_percent: 80, direction: 'forward-right' }, { reach_percent: 60, direction: 'up' }],
    return_to_start: true,
  }],
};

async function calibrate(patient, patientModel) {
  const { plan } = expectJson(await server.get('/api/calibration/plan'), 200, 'GET /api/calibration/plan');
  const s = await createSession(server, patient.id, { plan, patientModel });
  await command(server, s.id, 'start');
  await waitForState(server, s.id, 'completed', 120_000);
  return expectJson(await server.post(`/api/patients/${patient.id}/calibrations`, { session_id: s.id, notes: 'first' }), 201, 'POST calibrations');
}

// The distance from the centre to the ellipsoid along d (as engine/analysis/reach_workspace.cpp).
function reachAlong(w, d) {
  const n = Math.hypot(...d);
  let s = 0;
  for (let i = 0; i < 3; i++) s += ((d[0] * w.axes[i][0] + d[1] * w.axes[i][1] + d[2] * w.axes[i][2]) / n / w.semi_axes_m[i]) ** 2;
  return 1 / Math.sqrt(s);
}
const beyond = (w, p) => {
  const d = p.map((v, k) => v - w.centre[k]);
  return Math.hypot(...d) - reachAlong(w, d);
};

test('a short reach calibrates to a smaller workspace than a healthy one, and the history is kept', { timeout: 300_000 }, async () => {
  const healthy = await calibrate(right, { strength: 1, seed: 3 });
  const short = await calibrate(left, { strength: 1, seed: 3, reach_m: 0.08 });
  reach.healthy = healthy.workspace;
  reach.short = short.workspace;
  console.log('healthy reach (m):', JSON.stringify(healthy.workspace.reach_m));
  console.log('short reach (m):  ', JSON.stringify(short.workspace.reach_m));
  for (const k of ['forward', 'back', 'left', 'right', 'up', 'down']) {
    assert.ok(healthy.workspace.reach_m[k] > 0.14, `healthy ${k}: ${healthy.workspace.reach_m[k]}`);
    assert.ok(short.workspace.reach_m[k] < 0.09 && short.workspace.reach_m[k] > 0.05, `short ${k}: ${short.workspace.reach_m[k]}`);
  }
  assert.equal(healthy.source, 'session');
  assert.equal(healthy.recorded_by_username, 'admin');
  assert.equal(healthy.notes, 'first');
  assert.ok(healthy.point_count >= 200 && healthy.points.length <= 2000, `${healthy.point_count} points, ${healthy.points.length} kept`);
  // Recalibrated from points given directly: the newest is the one plans use; both are listed.
  const ring = [];
  for (let i = 0; i < 40; i++) {
    const a = (2 * Math.PI * i) / 40;
    ring.push([0.06 * Math.cos(a), 0.06 * Math.sin(a), (i % 2 ? 0.02 : -0.02)]);
  }
  const again = expectJson(await server.post(`/api/patients/${left.id}/calibrations`, { points: ring }), 201, 'POST points');
  assert.equal(again.source, 'points');
  const list = expectJson(await server.get(`/api/patients/${left.id}/calibrations`), 200, 'GET calibrations');
  assert.deepEqual(list.calibrations.map((c) => c.id), [short.id, again.id], 'oldest first, none lost');
  assert.equal(list.latest.id, again.id);
  reach.short = again.workspace;
});

test('bad calibrations are refused with what to do, and nothing stored is lost', async () => {
  const before = expectJson(await server.get(`/api/patients/${left.id}/calibrations`), 200, 'GET').calibrations.length;
  const few = expectError(await server.post(`/api/patients/${left.id}/calibrations`, { points: [[0, 0, 0], [0.1, 0, 0]] }), 422, 'invalid_field', 'points', 'two points');
  assert.match(few.message, /at least 20 points \(got 2\)/);
  const far = Array.from({ length: 30 }, (_, i) => [0.1 * Math.cos(i), 0.1 * Math.sin(i), 0]);
  far[7] = [0.5, 0, 0];
  const outside = expectError(await server.post(`/api/patients/${left.id}/calibrations`, { points: far }), 422, 'invalid_field', 'points[7]', 'a point past the robot');
  assert.match(outside.message, /robot's column axis/);
  const flat = Array.from({ length: 30 }, (_, i) => [0.001 * i, 0, 0]);
  assert.match(expectError(await server.post(`/api/patients/${left.id}/calibrations`, { points: flat }), 422, 'invalid_field', 'points', 'a line').message, /span only/);
  const limp = await createSession(server, left.id, { plan: (await server.get('/api/calibration/plan')).json.plan, patientModel: { strength: 0, seed: 1 } });
  expectError(await server.post(`/api/patients/${left.id}/calibrations`, { session_id: limp.id }), 409, 'conflict', 'session_id', 'a session not run yet');
  await command(server, limp.id, 'start');
  await waitForState(server, limp.id, 'completed', 120_000);
  const still = expectError(await server.post(`/api/patients/${left.id}/calibrations`, { session_id: limp.id }), 422, 'invalid_field', 'session_id', 'a limp arm that did not move');
  assert.match(still.message, /span only/);
  expectError(await server.post(`/api/patients/${right.id}/calibrations`, { session_id: limp.id }), 404, 'not_found', 'session_id', 'another patient\u2019s session');
  expectError(await server.post(`/api/patients/${left.id}/calibrations`, {}), 422, 'missing_field', 'session_id', 'neither');
  const after = expectJson(await server.get(`/api/patients/${left.id}/calibrations`), 200, 'GET').calibrations.length;
  assert.equal(after, before);
});

test('a relative plan resolves inside the patient\u2019s reach, is stored resolved, and runs mirrored for the other arm', async () => {
  const forRight = expectJson(await server.post('/api/sessions', { patient_id: right.id, plan: RELATIVE }), 201, 'POST session (right arm)');
  const forLeft = expectJson(await server.post('/api/sessions', { patient_id: left.id, plan: RELATIVE }), 201, 'POST session (left arm)');
  assert.equal(forRight.fitted.mirrored, false);
  assert.equal(forLeft.fitted.mirrored, true);
  assert.equal(forLeft.fitted.resolved_places, 3);
  for (const [s, w] of [[forRight, reach.healthy], [forLeft, reach.short]]) {
    const stored = expectJson(await server.get(`/api/sessions/${s.id}`), 200, 'GET session').plan;
    const [target, up] = stored.exercises[0].targets;
    assert.ok(Array.isArray(target) && Array.isArray(stored.exercises[0].start), 'stored in metres');
    assert.ok(Math.abs(beyond(w, target) + 0.2 * reachAlong(w, target.map((v, k) => v - w.centre[k]))) < 1e-6, `80 % of the reach: ${target}`);
    assert.ok(up[2] > w.centre[2], 'up is up');
    assert.deepEqual(s.fitted.warnings, []);
    if (s === forRight) {
      assert.equal(stored.arm, 'right');
      assert.ok(target[1] > w.centre[1] + 0.02, `forward-right is to the patient's right: ${target}`);
    } else {
      assert.equal(stored.arm, 'left');
      assert.ok(target[1] < w.centre[1] - 0.02, `mirrored: forward-right became forward-left: ${target}`);
    }
  }
  // A plan in metres for the right arm is mirrored too: y negated.
  const metres = { arm: 'right', exercises: [{ kind: 'point_to_point', targets: [[0.1, 0.06, 0]] }] };
  const m = expectJson(await server.post('/api/sessions', { patient_id: left.id, plan: metres }), 201, 'POST metres plan');
  assert.deepEqual(m.plan.exercises[0].targets, [[0.1, -0.06, 0]]);
  // A saved plan is fitted when it is saved.
  const saved = expectJson(await server.post(`/api/patients/${left.id}/plans`, { name: 'Relative', plan: RELATIVE }), 201, 'POST plan');
  assert.equal(saved.fitted.mirrored, true);
  assert.ok(Array.isArray(saved.plan.exercises[0].targets[0]), 'saved in metres');
});

test('places beyond the calibrated reach are warned of, beyond the robot refused, and without a calibration the plan is refused', async () => {
  const far = { exercises: [{ kind: 'point_to_point', start: { reach_percent: 0 }, targets: [{ reach_percent: 140, direction: 'forward' }] }] };
  const s = expectJson(await server.post('/api/sessions', { patient_id: left.id, plan: far }), 201, 'POST beyond the reach');
  assert.equal(s.fitted.warnings.length, 1);
  assert.equal(s.fitted.warnings[0].field, 'plan.exercises[0].targets[0]');
  assert.match(s.fitted.warnings[0].message, /cm beyond the patient's calibrated reach/);
  const absolute = { exercises: [{ kind: 'point_to_point', targets: [[0.15, 0, 0]] }] };
  const a = expectJson(await server.post('/api/sessions', { patient_id: left.id, plan: absolute }), 201, 'POST a point in metres beyond the reach');
  assert.equal(a.fitted.warnings.length, 1, 'places in metres are checked against the reach too');
  const robot = { exercises: [{ kind: 'point_to_point', start: { reach_percent: 0 }, targets: [{ reach_percent: 150, direction: 'forward' }] }] };
  expectError(await server.post('/api/sessions', { patient_id: right.id, plan: robot }), 422, 'invalid_field', 'plan.exercises[0].targets[0]', 'past the robot');
  expectError(await server.post('/api/sessions', { patient_id: right.id, plan: { exercises: [{ kind: 'point_to_point', targets: [{ reach_percent: 50, direction: 'sideways' }] }] } }),
    422, 'invalid_field', 'plan.exercises[0].targets[0].direction', 'an unknown direction');
  expectError(await server.post('/api/sessions', { patient_id: right.id, plan: { exercises: [{ kind: 'point_to_point', targets: [{ reach_percent: 50 }] }] } }),
    422, 'invalid_field', 'plan.exercises[0].targets[0].direction', 'no direction');
  const nobody = await createPatient(server, { display_name: 'Not calibrated', affected_side: 'right' });
  const refused = expectError(await server.post('/api/sessions', { patient_id: nobody.id, plan: RELATIVE }), 422, 'invalid_field', 'plan.exercises[0].start', 'no calibration');
  assert.match(refused.message, /has no reach calibration yet: calibrate their reach first/);
  // The preview fits the plan when given the patient, else shows it for the robot's whole reach.
  const preview = expectJson(await server.post('/api/plans/preview', { plan: RELATIVE, patient_id: left.id }), 200, 'preview for a patient');
  assert.equal(preview.fitted.calibrated, true);
  assert.equal(preview.fitted.mirrored, true);
  const general = expectJson(await server.post('/api/plans/preview', { plan: RELATIVE }), 200, 'preview without a patient');
  assert.equal(general.fitted.calibrated, false);
});

test('the exercise library: shipped presets by goal with pictures, a therapist\u2019s own versioned and private', async () => {
  const ann = await server.addUser('ann-fit', 'therapist');
  const bob = await server.addUser('bob-fit', 'therapist');
  const library = expectJson(await ann.get('/api/presets'), 200, 'GET /api/presets');
  assert.deepEqual(library.goals.map((g) => g.name), ['forward_reach', 'lateral_reach', 'reach_and_lift', 'up_and_over', 'choose_target', 'catch']);
  for (const goal of library.goals) assert.ok(library.presets.some((p) => p.goal === goal.name && p.shipped && p.read_only), `a shipped preset for ${goal.name}`);
  const forward = library.presets.find((p) => p.key === 'forward_reach');
  const svg = await ann.get(forward.picture);
  assert.equal(svg.status, 200);
  assert.match(svg.headers['content-type'], /^image\/svg\+xml/);
  assert.match(svg.text, /<title>Forward reach<\/title>/);
  assert.doesNotMatch(svg.text, /class="reach"/, 'no patient: no reach drawn');
  const fitted = await server.get(`${forward.picture}?patient_id=${left.id}`);
  assert.match(fitted.text, /class="reach"/, 'the patient\u2019s reach drawn');
  expectError(await ann.get(`${forward.picture}?patient_id=${left.id}`), 404, 'not_found', 'patient_id', 'a patient ann may not see');

  const exercise = { ...forward.exercise, targets: [{ reach_percent: 90, direction: 'forward' }] };
  const v1 = expectJson(await ann.post('/api/presets', { name: 'Long reach', goal: 'forward_reach', purpose: 'Further.', exercise }), 201, 'POST preset');
  const v2 = expectJson(await ann.post('/api/presets', { name: 'Long reach', goal: 'forward_reach', exercise: { ...exercise, repetitions: 6 } }), 201, 'POST preset again');
  assert.deepEqual([v1.version, v2.version, v1.key === v2.key, v1.shipped], [1, 2, true, false]);
  const mine = expectJson(await ann.get('/api/presets'), 200, 'GET').presets.filter((p) => !p.shipped);
  assert.deepEqual(mine.map((p) => [p.name, p.version]), [['Long reach', 2]], 'the newest version listed');
  assert.equal(expectJson(await ann.get(`/api/presets/${v1.id}`), 200, 'GET v1').exercise.repetitions, 4, 'the first version kept');
  assert.equal(expectJson(await bob.get('/api/presets'), 200, 'GET as bob').presets.filter((p) => !p.shipped).length, 0, 'private to ann');
  expectError(await bob.get(`/api/presets/${v2.id}`), 404, 'not_found', 'id', 'another therapist\u2019s preset');
  expectError(await ann.post('/api/presets', { name: 'X', goal: 'juggling', exercise }), 422, 'invalid_field', 'goal', 'an unknown goal');
  expectError(await ann.post('/api/presets', { name: 'X', goal: 'catch', exercise: { ...exercise, targets: [{ reach_percent: 300, direction: 'forward' }] } }),
    422, 'invalid_field', 'exercise.targets[0].reach_percent', 'a share past 150 %');
  expectError(await ann.post('/api/presets', { name: 'X', goal: 'catch' }), 422, 'missing_field', 'exercise', 'no exercise');
});
