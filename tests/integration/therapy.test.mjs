// Every exercise kind and therapy mode through the real binary: `bead simulate` reports each
// trial with its kind, mode, selection and outcome; the server validates whole plans (errors
// name the path) and stores and returns the trials of a session in every mode.
//
// Environment: BEAD_BIN = the bead binary; BEAD_WEB = the web root (defaults to web/ here).
import { describe, test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

import { startServer, makeTempDir } from './lib/server.mjs';
import {
  clone, createPatient, createSession, command, waitForState, expectJson, expectError, runBead,
} from './lib/bead.mjs';

const HERE = path.dirname(fileURLToPath(import.meta.url));
process.env.BEAD_WEB ??= path.resolve(HERE, '../../web');


// Every kind in its modes, and a patient that can do them (tests/fixtures; README's example).
const FIXTURES = path.resolve(HERE, '../fixtures');
const EVERY_KIND = Object.freeze(JSON.parse(fs.readFileSync(path.join(FIXTURES, 'every_kind_plan.json'), 'utf8')));
const PATIENT = Object.freeze(JSON.parse(fs.readFileSync(path.join(FIXTURES, 'healthy_patient.json'), 'utf8')));
const FORK_TARGETS = EVERY_KIND.exercises.find((e) => e.kind === 'fork').targets;
const TRIAL_KEYS = ['exercise', 'kind', 'mode', 'target', 'selected_target', 'intended_target', 'outcome',
  'movement_time_s', 'tracking_rms_m'];

const dist = (a, b) => Math.hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);

function checkTrials(trials, what) {
  const outbound = trials.filter((t) => !t.is_return);
  for (const t of trials) {
    for (const k of TRIAL_KEYS) assert.ok(k in t, `${what}: trial ${t.index} lacks "${k}": ${JSON.stringify(t)}`);
  }
  const byKind = (k) => outbound.filter((t) => t.kind === k);
  assert.deepEqual([...new Set(outbound.map((t) => t.kind))].sort(),
                   ['fork', 'intercept', 'point_to_point', 'superposition', 'up_and_over'], `${what}: kinds of the outbound trials`);
  const forks = byKind('fork');
  assert.equal(forks.length, 6, `${what}: expected 6 fork trials, got ${forks.length}`);
  for (const t of forks) {
    assert.equal(t.selected_target, t.intended_target, `${what}: fork trial ${t.index}: selected ${t.selected_target}, intended ${t.intended_target}`);
    assert.ok(dist(t.target, FORK_TARGETS[t.selected_target]) < 1e-9, `${what}: fork trial ${t.index}: target is the selected one`);
    assert.equal(t.robot_initiated, false, `${what}: fork trial ${t.index}: the patient initiated`);
  }
  const [ball] = byKind('intercept');
  assert.equal(ball.outcome, 'caught', `${what}: the intercept: expected caught, got ${ball.outcome}`);
  for (const t of trials.filter((x) => x.kind !== 'intercept')) {
    assert.equal(t.outcome, 'reached', `${what}: trial ${t.index} (${t.kind}, ${t.mode}): expected reached, got ${t.outcome}`);
  }
  const switched = byKind('superposition').find((t) => t.mode === 'passive');
  assert.ok(dist(switched.target, [0.12, -0.08, 0]) < 1e-9 && switched.endpoint_error_m < 0.005,
            `${what}: target switching reaches the new target: ${JSON.stringify(switched)}`);
}

describe('bead simulate: every kind and mode', () => {
  let tmp;
  before(() => { tmp = makeTempDir('bead-it-therapy-'); });
  after(() => tmp?.cleanup());

  test('trials carry kind, mode, selection and outcome; forks select the intended target; the ball is caught', () => {
    const plan = path.join(FIXTURES, 'every_kind_plan.json');
    const patient = path.join(FIXTURES, 'healthy_patient.json');
    const r = runBead(['simulate', '--plan', plan, '--patient', patient]);
    assert.equal(r.status, 0, `bead simulate: exit ${r.status}, stderr ${r.stderr}`);
    const out = JSON.parse(r.stdout);
    assert.equal(out.state, 'completed');
    checkTrials(out.trials, 'bead simulate');
    assert.ok(Array.isArray(out.events) && out.events.some((e) => e.kind === 'state_changed' && e.state === 'completed'),
              `bead simulate: expected the events with "completed", got ${JSON.stringify(out.events).slice(0, 300)}`);
    // The same plan, patient and seed give the same result.
    const again = JSON.parse(runBead(['simulate', '--plan', plan, '--patient', patient]).stdout);
    assert.deepEqual(again.trials, out.trials, 'bead simulate: a second run gives the same trials');
  });

  test('a device file outside its ranges is refused naming the field, exit 2', () => {
    const plan = path.join(tmp.dir, 'demo.json');
    const device = path.join(tmp.dir, 'device.json');
    fs.writeFileSync(plan, JSON.stringify(EVERY_KIND));
    for (const [body, field] of [[{ virtual_mass_kg: -2 }, 'device.virtual_mass_kg'], [{ control_rate_hz: 10000 }, 'device.control_rate_hz'],
      [{ force_cap_n: 40, arm: { breakaway_force_n: 60 } }, 'device.arm.breakaway_force_n']]) {
      fs.writeFileSync(device, JSON.stringify(body));
      const r = runBead(['simulate', '--plan', plan, '--device', device]);
      assert.equal(r.status, 2, `--device ${JSON.stringify(body)}: expected exit 2, got ${r.status}`);
      assert.ok(r.stderr.includes(field), `--device ${JSON.stringify(body)}: expected stderr to name ${field}, got ${r.stderr}`);
      assert.equal(r.stdout, '', 'nothing on stdout');
    }
    // The server refuses to start with it, before it opens its database.
    fs.writeFileSync(device, JSON.stringify({ virtual_mass_kg: -2 }));
    const db = path.join(tmp.dir, 'never.db');
    const serve = runBead(['serve', '--port', '0', '--db', db, '--device', device]);
    assert.equal(serve.status, 2, `bead serve --device (negative mass): expected exit 2, got ${serve.status}: ${serve.stderr}`);
    assert.ok(serve.stderr.includes('device.virtual_mass_kg'), `bead serve: expected stderr to name the field, got ${serve.stderr}`);
    assert.ok(!fs.existsSync(db), 'bead serve: the database was not created');
  });
});

describe('server: plans of every kind', () => {
  let server, patient;
  before(async () => {
    server = await startServer();
    patient = await createPatient(server);
  });
  after(async () => { await server?.stop(); });

  test('bad plans are refused as a whole with the path of the field and nothing is stored', async () => {
    const before = expectJson(await server.get(`/api/patients/${patient.id}/sessions`), 200, 'GET sessions').sessions.length;
    const cases = [
      [{ kind: 'point_to_point', targets: [[0.1, 0, 0], [0.5, 0, 0]] }, 'plan.exercises[0].targets[1]'],
      [{ kind: 'fork', mode: 'active_assisted', targets: [[0.1, 0, 0]] }, 'plan.exercises[0].targets'],
      [{ kind: 'fork', mode: 'active_assisted', targets: [[0.1, 0, 0], [0.12, 0.01, 0]] }, 'plan.exercises[0].targets[1]'],
      [{ kind: 'point_to_point', mode: 'active', targets: [[0.1, 0, 0]], corridor_m: 0 }, 'plan.exercises[0].corridor_m'],
      [{ kind: 'intercept', launch: { position: [2, 2, 0], velocity: [1, 1, 0] } }, 'plan.exercises[0].launch'],
      [{ kind: 'fork', mode: 'passive', targets: FORK_TARGETS }, 'plan.exercises[0].mode'],
      [{ kind: 'up_and_over', to: [0.1, 0, 0.1], height_m: 0.2 }, 'plan.exercises[0].height_m'],
      [{ kind: 'point_to_point', mode: 'active_assisted', targets: [[0.1, 0, 0]], force_threshold_n: 30, force_cap_n: 20 }, 'plan.exercises[0].force_threshold_n'],
    ];
    for (const [exercise, field] of cases) {
      const plan = { exercises: [clone(EVERY_KIND.exercises[0]), exercise] };
      const shifted = field.replace('exercises[0]', 'exercises[1]');
      const res = await server.post('/api/sessions', { patient_id: patient.id, plan, pacing: 'fast' });
      const err = expectError(res, 422, undefined, shifted, `POST /api/sessions ${JSON.stringify(exercise)}`);
      // The message names the field, by its path or (a point outside the reach) in words.
      assert.ok(err.message.includes(shifted) || err.message.startsWith('Exercise 2, '),
        `expected the message to name ${shifted}: ${err.message}`);
    }
    const after = expectJson(await server.get(`/api/patients/${patient.id}/sessions`), 200, 'GET sessions').sessions.length;
    assert.equal(after, before, 'no session was created by a refused plan');
  });

  test('a fast session of every kind stores its trials with their outcomes', async () => {
    const session = await createSession(server, patient.id, { plan: EVERY_KIND, patientModel: PATIENT });
    assert.ok(session.movements.some((m) => m.kind === 'fork' && m.targets.length === 3), 'movements list the fork\'s offered targets');
    await command(server, session.id, 'start');
    const finished = await waitForState(server, session.id, ['completed'], 60_000);
    const trials = expectJson(await server.get(`/api/sessions/${session.id}/trials`), 200, 'GET trials').trials;
    assert.equal(trials.length, finished.trials_total);
    checkTrials(trials, 'GET trials');
    // Every trial was analysed as it ended.
    for (const t of trials) {
      assert.equal(t.analysis_version, 2, `trial ${t.index}: analysis_version`);
      assert.ok(typeof t.metrics.movement_time_s === 'number' && typeof t.metrics.assistance_ratio === 'number',
                `trial ${t.index}: metrics ${JSON.stringify(t.metrics).slice(0, 200)}`);
      if (t.kind === 'fork') assert.equal(t.metrics.choice_correct, true, `fork trial ${t.index}: choice_correct`);
    }
  });

  test('progress: per session in date order, the median of each metric over its movements', async () => {
    const body = expectJson(await server.get(`/api/patients/${patient.id}/progress`), 200, 'GET progress');
    assert.equal(body.patient_id, patient.id);
    assert.ok(Array.isArray(body.metrics) && body.metrics.includes('sparc'), `metrics: ${JSON.stringify(body.metrics)}`);
    const done = body.sessions.filter((s) => s.trials > 0);
    assert.ok(done.length >= 1, `expected a session with analysed trials: ${JSON.stringify(body).slice(0, 300)}`);
    for (let i = 1; i < body.sessions.length; i++) {
      assert.ok(body.sessions[i].created_at >= body.sessions[i - 1].created_at, 'sessions in date order');
    }
    const m = done[done.length - 1].medians;
    assert.ok(m.movement_time_s > 0.3 && m.movement_time_s < 5, `median movement time ${m.movement_time_s}`);
    assert.ok(m.sparc < -1 && m.sparc > -5, `median SPARC ${m.sparc}`);
    assert.equal(m.choice_correct, 1, 'every fork chosen right');
    expectError(await server.get('/api/patients/987654/progress'), 404, 'not_found', undefined, 'progress of an unknown patient');
  });

  test('an invalid transition is a 409 that says the current state', async () => {
    const session = await createSession(server, patient.id);
    const res = await server.request('POST', `/api/sessions/${session.id}/resume`);
    const err = expectError(res, 409, 'invalid_transition', undefined, 'resume a created session');
    assert.ok(err.message.includes('created'), `expected the state in the message: ${err.message}`);
  });
});
