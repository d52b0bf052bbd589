// The dashboard's clinical workflow (issue 9) against the real server: patients edited,
// disabled and searched; the plan preview; plans saved per patient and run by later sessions;
// a trial's recorded path for the session review.
import { describe, test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

import { startServer, makeTempDir } from './lib/server.mjs';
import {
  DEMO_PLAN, LIMP, clone, expectJson, expectError, createPatient, createSession, command,
  waitForState, waitForSettled, getSession, dist, sleep,
} from './lib/bead.mjs';

const HERE = path.dirname(fileURLToPath(import.meta.url));
const EVERY_KIND = JSON.parse(fs.readFileSync(path.join(HERE, '..', 'fixtures', 'every_kind_plan.json'), 'utf8'));

const ids = (list) => list.map((p) => p.id);

describe('clinical workflow', () => {
  let tmp;
  let server;
  let ann; // a therapist
  let bob; // another one

  before(async () => {
    tmp = makeTempDir('bead-it-clinical-');
    server = await startServer({ dbPath: path.join(tmp.dir, 'bead.db'), dir: tmp.dir });
    ann = await server.addUser('ann');
    bob = await server.addUser('bob');
  });

  after(async () => {
    if (server) {
      const exit = await server.stop();
      assert.equal(exit.killed, false, `bead serve had to be killed; log:\n${server.logTail()}`);
    }
    tmp?.cleanup();
  });

  // ---- 1. Patients: edit, disable, search ----------------------------------------------------

  test('PATCH changes the given fields only, checked as POST checks them', async () => {
    const p = await createPatient(ann, { display_name: 'PA-1', birth_year: 1958, affected_side: 'left', notes: 'MCA' });
    assert.equal(p.disabled, false);
    assert.equal(p.disabled_at, null);

    let got = expectJson(await ann.request('PATCH', `/api/patients/${p.id}`, { json: { notes: 'follow-up in March' } }), 200, 'PATCH notes');
    assert.deepEqual(got, { ...p, notes: 'follow-up in March' }, 'only notes changed');
    got = expectJson(await ann.request('PATCH', `/api/patients/${p.id}`, {
      json: { display_name: '  PA-1b ', birth_year: null, affected_side: 'both' },
    }), 200, 'PATCH three fields');
    assert.equal(got.display_name, 'PA-1b', 'display_name trimmed');
    assert.equal(got.birth_year, null, 'birth_year null clears it');
    assert.equal(got.affected_side, 'both');
    assert.equal(got.notes, 'follow-up in March');
    assert.deepEqual(expectJson(await ann.get(`/api/patients/${p.id}`), 200, 'GET'), got, 'GET shows the change');

    const refusals = [
      [{}, 'missing_field', undefined],
      [{ ward: 3 }, 'unknown_field', 'ward'],
      [{ notes: 'x', owner_id: 5 }, 'unknown_field', 'owner_id'],
      [{ display_name: '   ' }, 'invalid_field', 'display_name'],
      [{ display_name: null }, 'invalid_field', 'display_name'],
      [{ birth_year: 1800 }, 'invalid_field', 'birth_year'],
      [{ affected_side: 'up' }, 'invalid_field', 'affected_side'],
      [{ notes: 'n'.repeat(2001) }, 'invalid_field', 'notes'],
    ];
    for (const [body, code, field] of refusals) {
      expectError(await ann.request('PATCH', `/api/patients/${p.id}`, { json: body }), 422, code, field, `PATCH ${JSON.stringify(body).slice(0, 60)}`);
    }
    assert.deepEqual(expectJson(await ann.get(`/api/patients/${p.id}`), 200, 'GET'), got, 'refused PATCHes changed nothing');
    expectError(await ann.request('PATCH', '/api/patients/9999', { json: { notes: 'x' } }), 404, 'not_found', undefined, 'PATCH unknown');
    expectError(await bob.request('PATCH', `/api/patients/${p.id}`, { json: { notes: 'x' } }), 404, 'not_found', undefined, 'PATCH by another therapist');
    expectError(await ann.request('PATCH', `/api/patients/${p.id}`, { body: 'not json', headers: { 'Content-Type': 'application/json' } }), 400, 'malformed_json', undefined, 'PATCH not JSON');
  });

  test('a disabled patient is hidden from the list and gets no sessions until enabled', async () => {
    const p = await createPatient(ann, { display_name: 'PD-1' });
    const before = Date.now();
    const disabled = expectJson(await ann.post(`/api/patients/${p.id}/disable`), 200, 'disable');
    assert.equal(disabled.disabled, true);
    assert.match(disabled.disabled_at, /^\d{4}-\d\d-\d\dT\d\d:\d\d:\d\dZ$/, 'disabled_at is a UTC time');
    assert.ok(Math.abs(Date.parse(disabled.disabled_at) - before) < 60_000, 'disabled_at is now');
    assert.deepEqual(expectJson(await ann.get(`/api/patients/${p.id}`), 200, 'GET disabled'), disabled, 'still readable');
    const again = expectJson(await ann.post(`/api/patients/${p.id}/disable`), 200, 'disable again');
    assert.equal(again.disabled_at, disabled.disabled_at, 'disabling again keeps disabled_at');

    assert.ok(!ids(expectJson(await ann.get('/api/patients'), 200, 'list').patients).includes(p.id), 'hidden by default');
    assert.ok(!ids(expectJson(await ann.get('/api/patients?include_disabled=false'), 200, 'list').patients).includes(p.id));
    assert.ok(ids(expectJson(await ann.get('/api/patients?include_disabled=true'), 200, 'list').patients).includes(p.id), 'listed with include_disabled=true');

    const refused = await ann.post('/api/sessions', { patient_id: p.id, plan: clone(DEMO_PLAN), pacing: 'fast' });
    const err = expectError(refused, 409, 'patient_disabled', 'patient_id', 'POST /api/sessions for a disabled patient');
    assert.match(err.message, /disabled/);
    assert.match(err.message, /enable/);
    expectError(await bob.post(`/api/patients/${p.id}/enable`), 404, 'not_found', undefined, 'enable by another therapist');

    const enabled = expectJson(await ann.post(`/api/patients/${p.id}/enable`), 200, 'enable');
    assert.equal(enabled.disabled, false);
    assert.equal(enabled.disabled_at, null);
    assert.ok(ids(expectJson(await ann.get('/api/patients'), 200, 'list').patients).includes(p.id), 'listed again');
    await createSession(ann, p.id);
    expectError(await ann.post('/api/patients/9999/disable'), 404, 'not_found', undefined, 'disable unknown');
  });

  test('GET /api/patients?q= finds a case-insensitive substring of the name or notes, % and _ literal', async () => {
    const mk = (display_name, notes = '') => createPatient(ann, { display_name, notes });
    const jansen = await mk('Q-Jansen', 'left MCA');
    const pct = await mk('Q-100% Smith');
    const under = await mk('Q-a_b', 'needs interpreter');
    const gone = await mk('Q-old jansen');
    expectJson(await ann.post(`/api/patients/${gone.id}/disable`), 200, 'disable');
    const mine = await createPatient(bob, { display_name: 'Q-Jansen of bob' });

    const q = async (query, view = ann) => ids(expectJson(await view.get(`/api/patients?${query}`), 200, query).patients);
    assert.deepEqual(await q('q=JANSEN'), [jansen.id]);
    assert.deepEqual(await q('q=jansen&include_disabled=true'), [gone.id, jansen.id], 'newest first');
    assert.deepEqual(await q('q=mca'), [jansen.id], 'in the notes');
    assert.deepEqual(await q(`q=${encodeURIComponent('%')}`), [pct.id], '% is literal');
    assert.deepEqual(await q('q=_'), [under.id], '_ is literal');
    assert.deepEqual(await q('q=Q-a_b'), [under.id]);
    assert.deepEqual(await q('q=nobody'), []);
    assert.deepEqual(await q('q=jansen', bob), [mine.id], 'a therapist finds only their own');
    assert.deepEqual(await q('q=jansen', server), [mine.id, jansen.id], 'an admin finds every one');
    assert.deepEqual(await q('q=Q-&include_disabled=true'), [gone.id, under.id, pct.id, jansen.id]);

    expectError(await ann.get(`/api/patients?q=${'x'.repeat(101)}`), 422, 'invalid_field', 'q', 'q of 101 characters');
    expectJson(await ann.get(`/api/patients?q=${'x'.repeat(100)}`), 200, 'q of 100 characters');
    for (const bad of ['yes', '1', '']) {
      expectError(await ann.get(`/api/patients?include_disabled=${bad}`), 422, 'invalid_field', 'include_disabled', `include_disabled=${bad}`);
    }
  });

  // ---- 3. Plan preview -----------------------------------------------------------------------

  test('POST /api/plans/preview lays out the plan with sampled paths, as a session would run it', async () => {
    const p = expectJson(await ann.post('/api/plans/preview', { plan: clone(DEMO_PLAN) }), 200, 'preview');
    assert.equal(p.trials_total, 8);
    assert.equal(p.duration_s, 16);
    assert.deepEqual(p.home, [0, 0, 0]);
    assert.deepEqual(p.workspace, { axis_x_m: 0.46, r_min_m: 0.28, r_max_m: 0.64, rotation_rad: 0.5, z_min_m: -0.2, z_max_m: 0.2, wall_m: 0.01 });
    const patient = await createPatient(ann, { display_name: 'PP-1' });
    const session = await createSession(ann, patient.id);
    assert.deepEqual(p.plan, session.plan, 'the normal form, as the session stores it');
    assert.equal(p.movements.length, session.movements.length);
    p.movements.forEach((m, i) => {
      const { path: sampled, ...summary } = m;
      assert.deepEqual(summary, session.movements[i], `movement ${i}: as the session lists it`);
      assert.equal(sampled.t.length, 76, `movement ${i}: 1.5 s at 50 Hz and the end`);
      assert.equal(sampled.t[0], 0);
      assert.equal(sampled.t[75], 1.5);
      assert.equal(sampled.position.length, 76);
      assert.equal(sampled.speed.length, 76);
      assert.ok(dist(sampled.position[0], m.from) < 1e-12 && dist(sampled.position[75], m.to) < 1e-12, `movement ${i}: from -> to`);
    });
    const slow = expectJson(await ann.post('/api/plans/preview', { plan: clone(DEMO_PLAN), rate_hz: 2 }), 200, 'rate_hz 2');
    assert.deepEqual(slow.movements[0].path.t, [0, 0.5, 1, 1.5]);
  });

  test('the preview of every kind: fork paths, the ball, the obstacle height', async () => {
    const p = expectJson(await ann.post('/api/plans/preview', { plan: EVERY_KIND, rate_hz: 20 }), 200, 'preview');
    const fork = p.movements.find((m) => m.kind === 'fork');
    assert.equal(fork.offered_paths.length, 3);
    fork.offered_paths.forEach((o, i) => {
      assert.equal(o.target, i);
      assert.equal(o.position.length, fork.path.t.length);
      assert.ok(dist(o.position.at(-1), fork.targets[i]) < 1e-12, `offered path ${i} ends at its target`);
    });
    const ball = p.movements.find((m) => m.kind === 'intercept');
    assert.equal(ball.ball.t.length, 31, '1.5 s of flight at 20 Hz');
    assert.deepEqual(ball.ball.position[0], [0.05, 0.35, -1]);
    assert.ok(ball.intercept_s > 0.3 && ball.intercept_s <= 1.5);
    // The robot's plan meets the ball: the path's end is where the ball is at intercept_s.
    const k = ball.ball.t.findIndex((t) => t >= ball.intercept_s - 1e-9);
    assert.ok(dist(ball.path.position.at(-1), ball.ball.position[k]) < 0.1, 'the path ends near the ball');
    const over = p.movements.find((m) => m.kind === 'up_and_over');
    assert.equal(over.height_m, 0.08);
    for (const m of p.movements) {
      if (m.kind !== 'fork') assert.ok(!('offered_paths' in m));
      if (m.kind !== 'intercept') assert.ok(!('ball' in m) && !('intercept_s' in m));
      if (m.kind !== 'up_and_over') assert.ok(!('height_m' in m));
    }
  });

  test('the preview refuses what POST /api/sessions refuses, naming the field, and caps the samples', async () => {
    const patient = await createPatient(ann, { display_name: 'PP-2' });
    const bad = { exercises: [{ kind: 'point_to_point', targets: [[0.1, 0, 0], [0.5, 0, 0]] }] };
    const a = expectError(await ann.post('/api/plans/preview', { plan: bad }), 422, 'invalid_field', 'plan.exercises[0].targets[1]', 'preview');
    const b = expectError(await ann.post('/api/sessions', { patient_id: patient.id, plan: bad }), 422, 'invalid_field', 'plan.exercises[0].targets[1]', 'session');
    assert.equal(a.message, b.message, 'the same message');
    expectError(await ann.post('/api/plans/preview', {}), 422, 'missing_field', 'plan', 'no plan');
    expectError(await ann.post('/api/plans/preview', { plan: clone(DEMO_PLAN), spec: {} }), 422, 'unknown_field', 'spec', 'unknown field');
    for (const rate of [0, 201, 'fast']) {
      expectError(await ann.post('/api/plans/preview', { plan: clone(DEMO_PLAN), rate_hz: rate }), 422, 'invalid_field', 'rate_hz', `rate_hz ${rate}`);
    }
    // 20 exercises × 50 targets × 2 (with returns) = 2000 movements of 2 s: 401 samples each at 200 Hz.
    const many = { exercises: Array.from({ length: 20 }, () => ({
      kind: 'point_to_point', targets: Array.from({ length: 50 }, (_, i) => [0.05 + 0.001 * i, 0, 0]), return_to_start: true,
    })) };
    const capped = expectError(await ann.post('/api/plans/preview', { plan: many, rate_hz: 200 }), 422, 'invalid_field', 'rate_hz', 'too many samples');
    assert.match(capped.message, /lower rate_hz/);
    // The same plan at 1 Hz (3 samples a movement) is drawn.
    const drawn = expectJson(await ann.post('/api/plans/preview', { plan: many, rate_hz: 1 }), 200, 'at 1 Hz');
    assert.equal(drawn.trials_total, 2000);
  });

  // ---- 2. Saved plans --------------------------------------------------------------------------

  test('plans are saved per patient, listed newest first, and run by sessions with plan_id', async () => {
    const patient = await createPatient(ann, { display_name: 'PS-1' });
    const other = await createPatient(ann, { display_name: 'PS-2' });
    const first = expectJson(await ann.post(`/api/patients/${patient.id}/plans`, { name: ' Reaching, week 1 ', plan: clone(DEMO_PLAN) }), 201, 'save');
    assert.equal(first.name, 'Reaching, week 1');
    assert.equal(first.patient_id, patient.id);
    assert.equal(first.trials_total, 8);
    assert.equal(first.duration_s, 16);
    assert.match(first.created_at, /Z$/);
    const inline = await createSession(ann, patient.id); // its own plan stays unnamed
    assert.equal(inline.plan_name, null);
    assert.ok(Number.isInteger(inline.plan_id));
    assert.deepEqual(first.plan, inline.plan, 'the normal form');
    const second = expectJson(await ann.post(`/api/patients/${patient.id}/plans`, { name: 'Every kind', plan: EVERY_KIND }), 201, 'save');

    const list = expectJson(await ann.get(`/api/patients/${patient.id}/plans`), 200, 'list').plans;
    const asListed = ({ fitted, ...saved }) => saved; // what fitting did is said when it is saved
    assert.deepEqual(list, [asListed(second), asListed(first)], 'newest first, named only');
    assert.equal(first.fitted.mirrored, false);
    assert.deepEqual(expectJson(await ann.get(`/api/patients/${other.id}/plans`), 200, 'list').plans, []);
    expectError(await bob.get(`/api/patients/${patient.id}/plans`), 404, 'not_found', undefined, 'another therapist');

    for (const [body, code, field] of [
      [{ plan: clone(DEMO_PLAN) }, 'missing_field', 'name'],
      [{ name: '  ', plan: clone(DEMO_PLAN) }, 'invalid_field', 'name'],
      [{ name: 'x'.repeat(101), plan: clone(DEMO_PLAN) }, 'invalid_field', 'name'],
      [{ name: 'no plan' }, 'missing_field', 'plan'],
      [{ name: 'bad', plan: { exercises: [{ kind: 'juggle' }] } }, 'invalid_field', 'plan.exercises[0].kind'],
      [{ name: 'x', plan: clone(DEMO_PLAN), tags: [] }, 'unknown_field', 'tags'],
    ]) {
      expectError(await ann.post(`/api/patients/${patient.id}/plans`, body), 422, code, field, `save ${JSON.stringify(body).slice(0, 60)}`);
    }
    assert.equal(expectJson(await ann.get(`/api/patients/${patient.id}/plans`), 200, 'list').plans.length, 2, 'refusals saved nothing');

    // A session of the saved plan refers to it.
    const s = expectJson(await ann.post('/api/sessions', { patient_id: patient.id, plan_id: first.id, patient_model: LIMP, pacing: 'fast' }), 201, 'session of plan_id');
    assert.equal(s.plan_id, first.id);
    assert.equal(s.plan_name, 'Reaching, week 1');
    assert.deepEqual(s.plan, first.plan);
    assert.equal(s.trials_total, 8);
    assert.equal(s.movements.length, 8);
    await command(ann, s.id, 'start');
    await waitForState(ann, s.id, 'completed', 30_000);
    const done = await waitForSettled(ann, s.id);
    assert.equal(done.plan_name, 'Reaching, week 1');
    assert.equal(done.trials_completed, 8);
    assert.deepEqual(expectJson(await ann.get(`/api/patients/${patient.id}/plans`), 200, 'list').plans, [asListed(second), asListed(first)], 'running it changed no saved plan');

    const mk = (body) => ann.post('/api/sessions', { patient_id: patient.id, pacing: 'fast', ...body });
    expectError(await mk({ plan_id: first.id, plan: clone(DEMO_PLAN) }), 422, 'invalid_field', 'plan', 'both');
    expectError(await mk({}), 422, 'missing_field', 'plan', 'neither');
    expectError(await mk({ plan_id: 99999 }), 404, 'not_found', 'plan_id', 'no such plan');
    expectError(await mk({ plan_id: 'one' }), 422, 'invalid_field', 'plan_id', 'not an id');
    expectError(await ann.post('/api/sessions', { patient_id: other.id, plan_id: first.id, pacing: 'fast' }), 404, 'not_found', 'plan_id', "another patient's plan");
    expectError(await ann.post('/api/sessions', { patient_id: other.id, plan_id: inline.plan_id, pacing: 'fast' }), 404, 'not_found', 'plan_id', "another patient's session plan");

    // Copying is the client's: load and save for the other patient.
    const copy = expectJson(await ann.post(`/api/patients/${other.id}/plans`, { name: `${first.name} (copy)`, plan: first.plan }), 201, 'copy');
    assert.deepEqual(copy.plan, first.plan);
    const s2 = expectJson(await ann.post('/api/sessions', { patient_id: other.id, plan_id: copy.id, pacing: 'fast' }), 201, 'session of the copy');
    assert.equal(s2.plan_name, 'Reaching, week 1 (copy)');
  });

  // ---- 4. A trial's recorded path ------------------------------------------------------------

  test("a finished trial's path: telemetry decimated, the planned path and the min-jerk fit of its analysis", async () => {
    const patient = await createPatient(ann, { display_name: 'PT-1' });
    const s = await createSession(ann, patient.id);
    await command(ann, s.id, 'start');
    await waitForState(ann, s.id, 'completed', 30_000);
    const trials = expectJson(await ann.get(`/api/sessions/${s.id}/trials`), 200, 'trials').trials;
    assert.equal(trials.length, 8);

    for (const trial of trials) {
      const p = expectJson(await ann.get(`/api/sessions/${s.id}/trials/${trial.index}/path`), 200, `path of trial ${trial.index}`);
      assert.equal(p.session_id, s.id);
      assert.equal(p.trial_index, trial.index);
      assert.equal(p.start_s, trial.start_s);
      assert.equal(p.end_s, trial.end_s);
      const n = p.t.length;
      for (const k of ['position', 'speed', 'bead', 'force_n']) assert.equal(p[k].length, n, `${k}: one per t`);
      // 1 kHz to 100 Hz: every 10th sample, and the last.
      assert.ok(Math.abs(n - ((trial.end_s - trial.start_s) * 100 + 1)) <= 2, `trial ${trial.index}: ${n} samples for ${trial.end_s - trial.start_s} s`);
      assert.ok(p.t[0] >= trial.start_s - 1e-9 && p.t[0] <= trial.start_s + 0.0015, `t starts at the trial's start: ${p.t[0]} vs ${trial.start_s}`);
      assert.ok(Math.abs(p.t.at(-1) - trial.end_s) <= 0.0015, `t ends at the trial's end: ${p.t.at(-1)} vs ${trial.end_s}`);
      assert.ok(Math.abs(p.t[1] - p.t[0] - 0.01) < 1e-9, `every 10th sample: ${p.t[1] - p.t[0]}`);
      assert.ok(dist(p.position.at(-1), trial.target) < 0.02, `the hand ends at the target`);
      const m = s.movements[trial.index];
      assert.equal(p.planned.t[0], trial.start_s, 'the planned path starts at the trial start');
      assert.ok(Math.abs(p.planned.t.at(-1) - (trial.start_s + m.duration_s)) < 1e-9, 'and lasts the movement');
      assert.equal(p.planned.t.length, 151);
      assert.ok(dist(p.planned.position[0], m.from) < 1e-12 && dist(p.planned.position.at(-1), m.to) < 1e-12);
      // The fit of the trial's own analysis.
      assert.ok(p.fit, `trial ${trial.index} moved: a fit`);
      assert.equal(p.fit.onset_s, trial.metrics.onset_s);
      assert.equal(p.fit.pmv_s, trial.metrics.pmv.time_s);
      assert.equal(p.fit.residual_area_m2, trial.metrics.min_jerk_fit.residual_area_m2);
      assert.equal(p.fit.adequate, trial.metrics.min_jerk_fit.adequate);
      assert.equal(p.fit.t[0], p.fit.onset_s);
      assert.ok(Math.abs(p.fit.t.at(-1) - p.fit.pmv_s) < 1e-9);
      assert.equal(p.fit.position.length, p.fit.t.length);
      assert.ok(Array.isArray(p.events));
      for (const e of p.events) assert.ok(e.t_s >= trial.start_s && e.t_s <= trial.end_s);
    }

    const full = expectJson(await ann.get(`/api/sessions/${s.id}/trials/0/path?rate_hz=1000`), 200, 'rate_hz 1000');
    assert.ok(Math.abs(full.t[1] - full.t[0] - 0.001) < 1e-9, 'every sample');
    const coarse = expectJson(await ann.get(`/api/sessions/${s.id}/trials/0/path?rate_hz=1`), 200, 'rate_hz 1');
    assert.equal(coarse.planned.t.length, 3, '0, 1, 1.5 s');

    expectError(await ann.get(`/api/sessions/${s.id}/trials/8/path`), 404, 'not_found', 'index', 'no trial 8');
    expectError(await ann.get(`/api/sessions/${s.id}/trials/-1/path`), 404, 'not_found', 'index', 'trial -1');
    expectError(await ann.get(`/api/sessions/${s.id}/trials/x/path`), 404, 'not_found', 'index', 'trial x');
    expectError(await ann.get('/api/sessions/99999/trials/0/path'), 404, 'not_found', undefined, 'no session');
    for (const rate of ['0', '1001', 'abc']) {
      expectError(await ann.get(`/api/sessions/${s.id}/trials/0/path?rate_hz=${rate}`), 422, 'invalid_field', 'rate_hz', `rate_hz=${rate}`);
    }
    expectError(await bob.get(`/api/sessions/${s.id}/trials/0/path`), 404, 'not_found', undefined, 'another therapist');
  });

  test('the paths of every kind: a fork planned to its selected target, each trial with its fit or null', async () => {
    const healthy = JSON.parse(fs.readFileSync(path.join(HERE, '..', 'fixtures', 'healthy_patient.json'), 'utf8'));
    const patient = await createPatient(ann, { display_name: 'PT-3' });
    const s = await createSession(ann, patient.id, { plan: EVERY_KIND, patientModel: healthy });
    await command(ann, s.id, 'start');
    await waitForState(ann, s.id, 'completed', 60_000);
    const trials = expectJson(await ann.get(`/api/sessions/${s.id}/trials`), 200, 'trials').trials;
    let forks = 0;
    for (const trial of trials) {
      const p = expectJson(await ann.get(`/api/sessions/${s.id}/trials/${trial.index}/path?rate_hz=50`), 200, `path of trial ${trial.index}`);
      const m = s.movements[trial.index];
      assert.equal(p.planned.t[0], trial.start_s);
      if (trial.kind === 'fork' && !trial.is_return) {
        ++forks;
        assert.ok(trial.selected_target >= 0, `fork trial ${trial.index} selected a target`);
        assert.ok(dist(p.planned.position.at(-1), m.targets[trial.selected_target]) < 1e-12,
                  `fork trial ${trial.index}: planned to the selected target ${trial.selected_target}`);
      }
      if (trial.metrics.error) {
        assert.equal(p.fit, null, `trial ${trial.index} (${trial.metrics.error}): no fit`);
      } else {
        assert.equal(p.fit.residual_area_m2, trial.metrics.min_jerk_fit.residual_area_m2, `trial ${trial.index}: the fit of its metrics`);
      }
      assert.equal(p.t.length, p.position.length);
    }
    assert.equal(forks, 6);
  });

  test('a running session: the trials that have ended are there, the others 404', async () => {
    const patient = await createPatient(ann, { display_name: 'PT-2' });
    const s = await createSession(ann, patient.id, { pacing: 'realtime' });
    await command(ann, s.id, 'start');
    try {
      const deadline = Date.now() + 20_000;
      let now = await getSession(ann, s.id);
      while (now.trials_completed < 1) {
        assert.ok(Date.now() < deadline, 'a first trial within 20 s');
        await sleep(100);
        now = await getSession(ann, s.id);
      }
      assert.equal(now.state, 'running');
      // The trial is stored when the writer has committed it (within about 0.3 s).
      let res;
      for (let i = 0; i < 30; ++i) {
        res = await ann.get(`/api/sessions/${s.id}/trials/0/path`);
        if (res.status === 200) break;
        await sleep(100);
      }
      const p = expectJson(res, 200, 'path of the first trial while running');
      assert.ok(p.t.length > 100, `${p.t.length} samples`);
      assert.ok(p.fit, 'a fit');
      expectError(await ann.get(`/api/sessions/${s.id}/trials/7/path`), 404, 'not_found', 'index', 'a trial not run yet');
    } finally {
      await ann.request('POST', `/api/sessions/${s.id}/stop`);
    }
  });
});
