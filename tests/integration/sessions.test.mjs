// Patients and a fast-paced passive session end to end against the real server and a real
// SQLite file: health, patients, session creation, run to completion, trials, full-rate
// telemetry CSV, events, determinism.
import { describe, test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import path from 'node:path';

import { startServer, makeTempDir } from './lib/server.mjs';
import {
  DEMO_PLAN, LIMP, CSV_HEADER, expectJson, createPatient, createSession, command, getSession,
  waitForState, waitForSettled, getCsv, parseCsv, dist,
} from './lib/bead.mjs';

const TOL = 1e-9;

// The movements the demo plan expands to (docs/api.md "Plans": each repetition runs the targets
// in order, with a return to `start` after each when return_to_start is set).
const O = [0, 0, 0];
const A = [0.12, 0, 0];
const B = [0, 0.1, 0.05];
const EXPECTED_MOVES = [
  [O, A, false], [A, O, true], [O, B, false], [B, O, true],
  [O, A, false], [A, O, true], [O, B, false], [B, O, true],
];

function assertVec(actual, expected, tol, what) {
  assert.ok(Array.isArray(actual) && actual.length === 3, `${what}: expected an [x, y, z] array, got ${JSON.stringify(actual)}`);
  const d = dist(actual, expected);
  assert.ok(d <= tol, `${what}: expected ${JSON.stringify(expected)} (±${tol} m), got ${JSON.stringify(actual)}`);
}

describe('sessions: patients and a fast passive session', () => {
  let tmp;
  let server;
  let patient;
  let session;
  let finished;
  let started;
  let atOnce;

  before(async () => {
    tmp = makeTempDir('bead-it-sessions-');
    server = await startServer({ dbPath: path.join(tmp.dir, 'bead.db'), dir: tmp.dir });
  });

  after(async () => {
    if (server) {
      const exit = await server.stop();
      assert.equal(exit.killed, false, `expected bead serve to exit within 5 s of SIGTERM; it had to be killed. Log:\n${server.logTail()}`);
    }
    tmp?.cleanup();
  });

  test('GET /healthz answers 200 {"status":"ok"}', async () => {
    const body = expectJson(await server.get('/healthz'), 200, 'GET /healthz');
    assert.deepEqual(body, { status: 'ok' }, `GET /healthz: expected {"status":"ok"}, got ${JSON.stringify(body)}`);
  });

  test('POST /api/patients creates a patient; GET returns it and the list holds it', async () => {
    const input = { display_name: 'P-014', birth_year: 1958, affected_side: 'left', notes: 'MCA stroke 2026-09' };
    patient = await createPatient(server, input);
    assert.ok(Number.isInteger(patient.id) && patient.id > 0, `expected an integer id > 0, got ${JSON.stringify(patient.id)}`);
    for (const [k, v] of Object.entries(input)) {
      assert.equal(patient[k], v, `created patient: expected ${k} = ${JSON.stringify(v)}, got ${JSON.stringify(patient[k])}`);
    }
    assert.ok(typeof patient.created_at === 'string' && !Number.isNaN(Date.parse(patient.created_at)),
              `created patient: expected created_at to be an ISO time, got ${JSON.stringify(patient.created_at)}`);
    assert.match(patient.created_at, /Z$/, `created_at: expected a UTC time ending in Z, got ${patient.created_at}`);

    const got = expectJson(await server.get(`/api/patients/${patient.id}`), 200, 'GET /api/patients/{id}');
    assert.deepEqual(got, patient, 'GET /api/patients/{id}: expected the same patient as POST returned');

    // Defaults: affected_side "unknown"; newest first in the list.
    const second = await createPatient(server, { display_name: '  P-015  ' });
    assert.equal(second.display_name, 'P-015', `display_name: expected it trimmed to "P-015", got ${JSON.stringify(second.display_name)}`);
    assert.equal(second.affected_side, 'unknown', `affected_side default: expected "unknown", got ${JSON.stringify(second.affected_side)}`);
    assert.notEqual(second.id, patient.id, 'expected a new id for the second patient');

    const list = expectJson(await server.get('/api/patients'), 200, 'GET /api/patients');
    assert.ok(Array.isArray(list.patients), `GET /api/patients: expected {"patients": [...]}, got ${JSON.stringify(list).slice(0, 200)}`);
    assert.equal(list.patients.length, 2, `GET /api/patients: expected 2 patients, got ${list.patients.length}`);
    assert.deepEqual(list.patients.map((p) => p.id), [second.id, patient.id], 'GET /api/patients: expected newest first');
    assert.deepEqual(list.patients[1], patient, 'GET /api/patients: expected the listed patient to equal the created one');
  });

  test('POST /api/sessions creates a fast session with the plan normalised and the movements laid out', async () => {
    session = await createSession(server, patient.id, { pacing: 'fast' });
    assert.ok(Number.isInteger(session.id) && session.id > 0, `expected an integer session id, got ${JSON.stringify(session.id)}`);
    assert.equal(session.patient_id, patient.id, 'session.patient_id: expected the patient given');
    assert.equal(session.state, 'created', `new session: expected state "created", got ${JSON.stringify(session.state)}`);
    assert.equal(session.pacing, 'fast', `expected pacing "fast", got ${JSON.stringify(session.pacing)}`);
    assert.equal(session.started_at, null, 'new session: expected started_at null');
    assert.equal(session.ended_at, null, 'new session: expected ended_at null');
    assert.equal(session.t_s, 0, `new session: expected t_s 0, got ${session.t_s}`);
    assert.equal(session.trials_completed, 0, 'new session: expected trials_completed 0');
    assert.equal(session.trials_total, 8, `demo plan: expected trials_total 8 (2 targets × return × 2 reps), got ${session.trials_total}`);

    // Every default filled in (docs/api.md "Exercise fields").
    const ex = session.plan?.exercises?.[0];
    assert.ok(ex, `session.plan: expected {"exercises": [...]}, got ${JSON.stringify(session.plan)}`);
    const expectedExercise = {
      kind: 'point_to_point', mode: 'passive', targets: DEMO_PLAN.exercises[0].targets, start: [0, 0, 0],
      return_to_start: true, duration_s: 1.5, repetitions: 2, rest_s: 0.5, stiffness_n_per_m: 1000,
      damping_ns_per_m: 40, assistance: 1, force_cap_n: 100,
    };
    for (const [k, v] of Object.entries(expectedExercise)) {
      assert.deepEqual(ex[k], v, `normalised plan: expected exercises[0].${k} = ${JSON.stringify(v)}, got ${JSON.stringify(ex[k])}`);
    }
    assert.equal(session.patient_model?.strength, 0, `patient_model.strength: expected 0, got ${JSON.stringify(session.patient_model)}`);
    assert.equal(session.patient_model?.seed, 7, `patient_model.seed: expected 7, got ${JSON.stringify(session.patient_model)}`);
    if ('weight_support' in (session.patient_model ?? {})) {
      assert.equal(session.patient_model.weight_support, 1, 'patient_model.weight_support: expected the default 1');
    }

    const mv = session.movements;
    assert.ok(Array.isArray(mv) && mv.length === 8, `expected 8 movements, got ${JSON.stringify(mv)?.slice(0, 200)}`);
    let prevEnd = 0;
    mv.forEach((m, i) => {
      const [from, to, isReturn] = EXPECTED_MOVES[i];
      assert.equal(m.index, i, `movements[${i}].index: expected ${i}, got ${m.index}`);
      assertVec(m.from, from, TOL, `movements[${i}].from`);
      assertVec(m.to, to, TOL, `movements[${i}].to`);
      assert.equal(m.is_return, isReturn, `movements[${i}].is_return: expected ${isReturn}`);
      assert.equal(m.duration_s, 1.5, `movements[${i}].duration_s: expected 1.5, got ${m.duration_s}`);
      assert.ok(Math.abs(m.start_s - (prevEnd + 0.5)) < 1e-6,
                `movements[${i}].start_s: expected the previous movement's end + rest 0.5 = ${prevEnd + 0.5}, got ${m.start_s}`);
      prevEnd = m.start_s + m.duration_s;
    });
    assert.ok(session.duration_s >= prevEnd - 1e-9 && session.duration_s <= prevEnd + 0.5 + 1e-9,
              `duration_s: expected between the last movement's end ${prevEnd} and that + rest, got ${session.duration_s}`);

    // The POST's answer alone says what fitting the plan to the patient did (docs/api.md "Plans
    // relative to the patient"): the demo plan, in metres and for no arm, is not changed.
    const { fitted, ...stored } = session;
    assert.deepEqual(fitted, { mirrored: false, resolved_places: 0, calibrated: false, reach: null, warnings: [] },
                     'POST /api/sessions: fitted of a plan in metres for a patient without a calibration');
    const got = await getSession(server, session.id);
    assert.deepEqual(got, stored, 'GET /api/sessions/{id}: expected the session as POST returned it (without fitted)');
  });

  test('start runs the fast session to "completed" by itself', async () => {
    started = await command(server, session.id, 'start');
    finished = await waitForState(server, session.id, 'completed', 30_000);
    // Read at once: a client that sees "completed" may read the results (checked below).
    atOnce = {
      trials: expectJson(await server.get(`/api/sessions/${session.id}/trials`), 200, 'GET trials').trials,
      events: expectJson(await server.get(`/api/sessions/${session.id}/events`), 200, 'GET events').events,
      csvRows: parseCsv((await getCsv(server, session.id)).text).rows.length,
    };
    assert.ok(['running', 'completed'].includes(started.state),
              `start: expected state running (or completed, fast), got ${JSON.stringify(started.state)}`);
    assert.equal(finished.trials_completed, 8, `completed: expected trials_completed 8, got ${finished.trials_completed}`);
    // duration_s is nominal: each trial also settles at its target, a few ticks with a limp arm.
    assert.ok(finished.t_s >= session.duration_s - 0.01 && finished.t_s <= session.duration_s + 0.05,
              `completed: expected t_s ≈ duration_s ${session.duration_s} (+ settling ≤ 50 ms), got ${finished.t_s}`);
  });

  test('the 200 reply to start carries started_at', () => {
    assert.ok(started, 'expected the session to have been started');
    assert.ok(typeof started.started_at === 'string' && !Number.isNaN(Date.parse(started.started_at)),
              `start: expected started_at to be set in the 200 reply, got ${JSON.stringify(started.started_at)}`);
  });

  test('as soon as GET reads "completed", its record is final: ended_at, all trials, events and telemetry', () => {
    assert.ok(finished && atOnce, 'expected the session to have completed');
    const created = Date.parse(finished.created_at);
    const startedAt = Date.parse(finished.started_at);
    const ended = Date.parse(finished.ended_at);
    assert.ok(!Number.isNaN(startedAt) && !Number.isNaN(ended),
              `GET as soon as the session reads "completed": expected ISO started_at and ended_at, got ${finished.started_at} / ${finished.ended_at}`);
    assert.ok(created <= startedAt && startedAt <= ended,
              `expected created_at <= started_at <= ended_at, got ${finished.created_at}, ${finished.started_at}, ${finished.ended_at}`);
    assert.equal(atOnce.trials.length, 8, `GET trials as soon as the session reads "completed": expected all 8 trials stored, got ${atOnce.trials.length}`);
    assert.ok(atOnce.events.some((e) => e.kind === 'state_changed' && e.state === 'completed'),
              `GET events as soon as the session reads "completed": expected the "completed" event, got ${JSON.stringify(atOnce.events)}`);
    const expectedRows = finished.duration_s * 1000;
    assert.ok(atOnce.csvRows >= 0.98 * expectedRows,
              `GET telemetry as soon as the session reads "completed": expected ≈ ${expectedRows} rows, got ${atOnce.csvRows}`);
  });

  test('trials: 8 completed movements tracked within 5 mm RMS with plausible timing', async () => {
    // The content checks below read the record once it is written (how soon: see above).
    await waitForSettled(server, session.id);
    const body = expectJson(await server.get(`/api/sessions/${session.id}/trials`), 200, 'GET trials');
    const trials = body.trials;
    assert.ok(Array.isArray(trials), `GET trials: expected {"trials": [...]}, got ${JSON.stringify(body).slice(0, 200)}`);
    assert.equal(trials.length, 8, `expected 8 trials (2 targets × return × 2 reps), got ${trials.length}`);
    let prevEnd = -Infinity;
    trials.forEach((t, i) => {
      const [from, to, isReturn] = EXPECTED_MOVES[i];
      const w = `trial ${i}`;
      assert.equal(t.index, i, `${w}: expected index ${i}, got ${t.index}`);
      assert.equal(t.exercise, 0, `${w}: expected exercise 0, got ${t.exercise}`);
      assert.equal(t.repetition, i < 4 ? 0 : 1, `${w}: expected repetition ${i < 4 ? 0 : 1}, got ${t.repetition}`);
      assert.equal(t.is_return, isReturn, `${w}: expected is_return ${isReturn}`);
      assertVec(t.from, from, TOL, `${w}.from`);
      assertVec(t.target, to, TOL, `${w}.target`);
      assert.equal(t.completed, true, `${w}: expected completed true`);
      assert.equal(t.planned_duration_s, 1.5, `${w}: expected planned_duration_s 1.5, got ${t.planned_duration_s}`);
      assert.ok(t.tracking_rms_m >= 0 && t.tracking_rms_m < 0.005,
                `${w}: expected tracking_rms_m < 0.005 m (limp patient, passive, default stiffness), got ${t.tracking_rms_m}`);
      assert.ok(t.tracking_max_m >= t.tracking_rms_m && t.tracking_max_m < 0.015,
                `${w}: expected rms <= tracking_max_m < 0.015 m, got max ${t.tracking_max_m}, rms ${t.tracking_rms_m}`);
      assert.ok(t.movement_time_s >= 0.5 && t.movement_time_s <= 2.0,
                `${w}: expected movement_time_s in 0.5..2.0 s for a 1.5 s planned movement, got ${t.movement_time_s}`);
      assert.ok(t.end_s > t.start_s, `${w}: expected end_s > start_s, got ${t.start_s}..${t.end_s}`);
      assert.ok(t.start_s >= prevEnd - 1e-9, `${w}: expected it to start after trial ${i - 1} ended (${prevEnd}), got ${t.start_s}`);
      const m = session.movements[i];
      assert.ok(t.start_s >= m.start_s - 0.002 && t.start_s <= m.start_s + 0.002 + 0.005 * i,
                `${w}: expected start_s ≈ the movement's nominal start ${m.start_s} (+ the settling of earlier trials), got ${t.start_s}`);
      assert.ok(t.endpoint_error_m >= 0 && t.endpoint_error_m < 0.01,
                `${w}: expected endpoint_error_m < 0.01 m, got ${t.endpoint_error_m}`);
      // Minimum jerk: peak speed = 1.875 · distance / duration; the hand tracks the bead.
      const vPeak = (1.875 * dist(from, to)) / 1.5;
      assert.ok(Math.abs(t.peak_speed_m_per_s - vPeak) <= 0.25 * vPeak,
                `${w}: expected peak_speed_m_per_s ≈ ${vPeak.toFixed(4)} (min jerk, ±25%), got ${t.peak_speed_m_per_s}`);
      prevEnd = t.end_s;
    });
  });

  test('telemetry CSV: documented header, one row per 1 ms tick, bead on the min-jerk path', async () => {
    const res = await getCsv(server, session.id);
    const csv = parseCsv(res.text);
    assert.ok(csv.header.startsWith('t_s,x_m,y_m,z_m'), `telemetry header: expected it to start with "t_s,x_m,y_m,z_m", got "${csv.header}"`);
    assert.equal(csv.header, CSV_HEADER, 'telemetry header: expected exactly the columns of docs/api.md');

    const expectedRows = finished.duration_s * 1000;
    assert.ok(Math.abs(csv.rows.length - expectedRows) <= 0.02 * expectedRows,
              `telemetry: expected ≈ ${expectedRows} rows (duration × 1 kHz, ±2%), got ${csv.rows.length}`);

    const numeric = CSV_HEADER.split(',').filter((c) => c !== 'state');
    const iT = csv.col('t_s');
    let prev = null;
    for (let r = 0; r < csv.rows.length; r++) {
      const row = csv.rows[r];
      for (const c of numeric) {
        const v = Number(row[csv.col(c)]);
        if (!Number.isFinite(v)) assert.fail(`telemetry row ${r + 1}: expected ${c} to be a finite number, got "${row[csv.col(c)]}"`);
      }
      const t = Number(row[iT]);
      if (prev !== null && Math.abs(t - prev - 0.001) > 1e-6) {
        assert.fail(`telemetry row ${r + 1}: expected t_s to increase by exactly 0.001 s, got ${prev} -> ${t}`);
      }
      prev = t;
    }
    const tFirst = Number(csv.rows[0][iT]);
    assert.ok(tFirst >= 0 && tFirst <= 0.001 + 1e-9, `telemetry: expected the first t_s in 0..0.001, got ${tFirst}`);
    assert.ok(prev >= finished.duration_s - 0.02 && prev <= finished.duration_s + 0.05, `telemetry: expected the last t_s ≈ ${finished.duration_s} (+ settling), got ${prev}`);

    const rowAt = (t) => csv.rows[Math.min(csv.rows.length - 1, Math.max(0, Math.round((t - tFirst) / 0.001)))];
    const vec = (row, a, b, c) => [Number(row[csv.col(a)]), Number(row[csv.col(b)]), Number(row[csv.col(c)])];
    let maxHandBead = 0;
    for (const row of csv.rows) {
      maxHandBead = Math.max(maxHandBead, dist(vec(row, 'x_m', 'y_m', 'z_m'), vec(row, 'bead_x_m', 'bead_y_m', 'bead_z_m')));
    }
    assert.ok(maxHandBead < 0.015, `telemetry: expected the hand within 15 mm of the bead throughout, got max ${maxHandBead.toFixed(4)} m`);

    const trials = expectJson(await server.get(`/api/sessions/${session.id}/trials`), 200, 'GET trials').trials;
    session.movements.forEach((m, i) => {
      // The trial's own start: the nominal one plus the settling of the trials before it.
      const start = trials[i].start_s;
      const mid = rowAt(start + m.duration_s / 2);
      const end = rowAt(start + m.duration_s);
      const midpoint = m.from.map((f, k) => (f + m.to[k]) / 2);
      assertVec(vec(mid, 'bead_x_m', 'bead_y_m', 'bead_z_m'), midpoint, 1e-3, `telemetry: the bead halfway through movement ${i} (min jerk is symmetric)`);
      assertVec(vec(end, 'bead_x_m', 'bead_y_m', 'bead_z_m'), m.to, 1e-3, `telemetry: the bead at the end of movement ${i}`);
      assertVec(vec(end, 'x_m', 'y_m', 'z_m'), m.to, 0.01, `telemetry: the hand at the end of movement ${i}`);
      assert.equal(Number(mid[csv.col('trial_index')]), i, `telemetry: expected trial_index ${i} halfway through movement ${i}, got ${mid[csv.col('trial_index')]}`);
    });
    const seen = new Set(csv.rows.map((r) => Number(r[csv.col('trial_index')])));
    for (const v of seen) {
      assert.ok(v === -1 || (v >= 0 && v < 8), `telemetry: expected trial_index -1 (rest) or 0..7, got ${v}`);
    }
  });

  test('events: state changes to running and to completed', async () => {
    const body = expectJson(await server.get(`/api/sessions/${session.id}/events`), 200, 'GET events');
    assert.ok(Array.isArray(body.events), `GET events: expected {"events": [...]}, got ${JSON.stringify(body).slice(0, 200)}`);
    const states = body.events.filter((e) => e.kind === 'state_changed');
    const running = states.find((e) => e.state === 'running');
    const completed = states.find((e) => e.state === 'completed');
    assert.ok(running, `events: expected a state_changed to "running", got ${JSON.stringify(body.events)}`);
    assert.ok(completed, `events: expected a state_changed to "completed", got ${JSON.stringify(body.events)}`);
    assert.ok(running.t_s <= 0.001 + 1e-9, `events: expected "running" at t_s ≈ 0, got ${running.t_s}`);
    assert.ok(completed.t_s >= finished.duration_s - 0.01 && completed.t_s <= finished.duration_s + 0.05,
              `events: expected "completed" at t_s ≈ ${finished.duration_s} (+ settling ≤ 50 ms), got ${completed.t_s}`);
    assert.ok(states.indexOf(running) < states.indexOf(completed), 'events: expected "running" before "completed"');
    for (let i = 1; i < body.events.length; i++) {
      assert.ok(body.events[i].t_s >= body.events[i - 1].t_s, `events: expected them in time order, got ${JSON.stringify(body.events)}`);
    }
  });

  test('determinism: a second identical fast session gives byte-identical telemetry and equal trials', async () => {
    const s2 = await createSession(server, patient.id, { pacing: 'fast', plan: DEMO_PLAN, patientModel: LIMP });
    assert.notEqual(s2.id, session.id, 'expected a new session id');
    await command(server, s2.id, 'start');
    await waitForState(server, s2.id, 'completed', 30_000);
    // Compare the stored records once written (how soon they are is checked above).
    await waitForSettled(server, session.id);
    await waitForSettled(server, s2.id);
    const csvText = (await getCsv(server, session.id)).text;
    const csv2 = (await getCsv(server, s2.id)).text;
    assert.ok(csvText.split('\n').length > 1000, 'expected the first session telemetry to be there');
    if (csv2 !== csvText) {
      const a = csvText.split('\n');
      const b = csv2.split('\n');
      const i = a.findIndex((l, k) => l !== b[k]);
      assert.fail(`determinism: expected byte-identical telemetry CSV for the same plan, patient model and seed; ` +
                  `first difference at line ${i + 1}:\n  ${a[i]}\n  ${b[i]}\n(lines: ${a.length} vs ${b.length})`);
    }
    const t1 = expectJson(await server.get(`/api/sessions/${session.id}/trials`), 200, 'GET trials 1');
    const t2 = expectJson(await server.get(`/api/sessions/${s2.id}/trials`), 200, 'GET trials 2');
    assert.deepEqual(t2, t1, 'determinism: expected identical trials for identical sessions');

    const list = expectJson(await server.get(`/api/patients/${patient.id}/sessions`), 200, 'GET /api/patients/{id}/sessions');
    assert.ok(Array.isArray(list.sessions), `expected {"sessions": [...]}, got ${JSON.stringify(list).slice(0, 200)}`);
    assert.deepEqual(list.sessions.map((s) => s.id), [s2.id, session.id], "GET /api/patients/{id}/sessions: expected the patient's two sessions, newest first");
    assert.deepEqual(list.sessions.map((s) => s.duration_s), [s2.duration_s, session.duration_s],
                     'GET /api/patients/{id}/sessions: expected each session with its nominal duration_s, as its own read shows it');
    assert.ok(list.sessions.every((s) => !('movements' in s)), 'a list of sessions lays out no plan (no movements)');
  });
});
