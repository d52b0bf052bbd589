// Bad input gets the documented error shape and status (docs/api.md "Errors"), naming the
// field; unknown ids get 404; invalid state changes get 409; an oversized body gets 413; and
// nothing stored is changed by any of it. Hostile JSON (nested 60,000 levels deep, a repeated
// key) is refused with 400 while the parse is still shallow, by the server and the command line.
import { describe, test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';

import { startServer, makeTempDir } from './lib/server.mjs';
import { openWs } from './lib/ws_client.mjs';
import {
  DEMO_PLAN, LIMP, clone, expectJson, expectError, createPatient, createSession, command,
  waitForState, waitForSettled, getCsv, sha256, getSession, runBead,
} from './lib/bead.mjs';

const MiB = 1024 * 1024;

function planWith(mutate) {
  const plan = clone(DEMO_PLAN);
  mutate(plan.exercises[0], plan);
  return plan;
}

describe('bad input: errors name the field and change nothing', () => {
  let tmp;
  let server;
  let patient;
  let completed; // a session run to completion
  let idle; // a session left in "created"
  let spare; // a session used for start-twice
  let before1;

  const sessionBody = (over = {}) => ({ patient_id: patient.id, plan: clone(DEMO_PLAN), patient_model: { ...LIMP }, pacing: 'fast', ...over });

  async function snapshot() {
    const get = async (p) => expectJson(await server.get(p), 200, `GET ${p}`);
    return {
      patient: await get(`/api/patients/${patient.id}`),
      patients: await get('/api/patients'),
      completed: await get(`/api/sessions/${completed.id}`),
      idle: await get(`/api/sessions/${idle.id}`),
      trials: await get(`/api/sessions/${completed.id}/trials`),
      events: await get(`/api/sessions/${completed.id}/events`),
      csv: sha256((await getCsv(server, completed.id)).raw),
      patientSessionCount: (await get(`/api/patients/${patient.id}/sessions`)).sessions.length,
    };
  }

  before(async () => {
    tmp = makeTempDir('bead-it-bad-');
    server = await startServer({ dbPath: path.join(tmp.dir, 'bead.db'), dir: tmp.dir });
    patient = await createPatient(server, { display_name: 'BAD-1', birth_year: 1950, affected_side: 'both', notes: 'n' });
    completed = await createSession(server, patient.id);
    await command(server, completed.id, 'start');
    await waitForState(server, completed.id, 'completed', 30_000);
    completed = await waitForSettled(server, completed.id);
    idle = await createSession(server, patient.id);
    spare = await createSession(server, patient.id);
    before1 = await snapshot();
  });

  after(async () => {
    if (server) {
      const exit = await server.stop();
      assert.equal(exit.killed, false, `expected bead serve to exit within 5 s of SIGTERM; it had to be killed. Log:\n${server.logTail()}`);
    }
    tmp?.cleanup();
  });

  test('malformed JSON and a body that is not an object → 400 malformed_json', async () => {
    const raw = (p, body) => server.request('POST', p, { body, headers: { 'Content-Type': 'application/json' } });
    expectError(await raw('/api/patients', '{"display_name": '), 400, 'malformed_json', undefined, 'POST /api/patients with truncated JSON');
    expectError(await raw('/api/patients', 'display_name=P'), 400, 'malformed_json', undefined, 'POST /api/patients with a form body');
    expectError(await raw('/api/patients', '[{"display_name": "P"}]'), 400, 'malformed_json', undefined, 'POST /api/patients with a JSON array');
    expectError(await raw('/api/patients', '"P"'), 400, 'malformed_json', undefined, 'POST /api/patients with a JSON string');
    expectError(await raw('/api/patients', ''), 400, 'malformed_json', undefined, 'POST /api/patients with an empty body');
    expectError(await raw('/api/sessions', '{"patient_id": 1,'), 400, 'malformed_json', undefined, 'POST /api/sessions with truncated JSON');
  });

  test('patients: missing, wrong-typed, out-of-range and unknown fields → 422 naming the field', async () => {
    const cases = [
      [{}, 'missing_field', 'display_name', 'no display_name'],
      [{ birth_year: 1950 }, 'missing_field', 'display_name', 'no display_name, other fields present'],
      [{ display_name: 42 }, 'invalid_field', 'display_name', 'display_name a number'],
      [{ display_name: '   ' }, 'invalid_field', 'display_name', 'display_name blank after trimming'],
      [{ display_name: 'x'.repeat(101) }, 'invalid_field', 'display_name', 'display_name of 101 characters'],
      [{ display_name: 'P', birth_year: 'x' }, 'invalid_field', 'birth_year', 'birth_year "x"'],
      [{ display_name: 'P', birth_year: 1958.5 }, 'invalid_field', 'birth_year', 'birth_year not an integer'],
      [{ display_name: 'P', birth_year: 1899 }, 'invalid_field', 'birth_year', 'birth_year 1899'],
      [{ display_name: 'P', birth_year: new Date().getUTCFullYear() + 1 }, 'invalid_field', 'birth_year', 'birth_year next year'],
      [{ display_name: 'P', affected_side: 'middle' }, 'invalid_field', 'affected_side', 'affected_side "middle"'],
      [{ display_name: 'P', notes: 'n'.repeat(2001) }, 'invalid_field', 'notes', 'notes of 2001 characters'],
      [{ display_name: 'P', notes: 5 }, 'invalid_field', 'notes', 'notes a number'],
      [{ display_name: 'P', ssn: '123-45-6789' }, 'unknown_field', 'ssn', 'an unknown field'],
    ];
    for (const [body, code, field, what] of cases) {
      expectError(await server.post('/api/patients', body), 422, code, field, `POST /api/patients, ${what}`);
    }
  });

  test('sessions: an unknown patient → 404 (docs/api.md: 404 not_found for an unknown id)', async () => {
    const err = expectError(await server.post('/api/sessions', sessionBody({ patient_id: 999999 })), 404, 'not_found', undefined,
                            'POST /api/sessions for patient 999999');
    if (err.field !== undefined) {
      assert.equal(err.field, 'patient_id', `POST /api/sessions for an unknown patient: expected field "patient_id" if named, got ${err.field}`);
    }
  });

  test('sessions: invalid plan, patient model and pacing → 422 naming the field path', async () => {
    const cases = [
      [sessionBody({ plan: planWith((e) => { e.duration_s = -1; }) }), 'invalid_field', 'plan.exercises[0].duration_s', 'duration_s -1'],
      [sessionBody({ plan: planWith((e) => { e.duration_s = 0.1; }) }), 'invalid_field', 'plan.exercises[0].duration_s', 'duration_s 0.1 (< 0.2)'],
      [sessionBody({ plan: planWith((e) => { e.duration_s = '1.5'; }) }), 'invalid_field', 'plan.exercises[0].duration_s', 'duration_s a string'],
      [sessionBody({ plan: planWith((e) => { e.targets[0] = [0, 0, 0.3]; }) }), 'invalid_field', 'plan.exercises[0].targets[0]', 'targets[0] above the workspace (z 0.3 > 0.2)'],
      [sessionBody({ plan: planWith((e) => { e.targets[0] = [-0.3, 0, 0]; }) }), 'invalid_field', 'plan.exercises[0].targets[0]', 'targets[0] beyond the reach (radius 0.76 > 0.64)'],
      [sessionBody({ plan: planWith((e) => { e.targets[1] = [0.3, 0, 0]; }) }), 'invalid_field', 'plan.exercises[0].targets[1]', 'targets[1] too close to the column (radius 0.16 < 0.28)'],
      [sessionBody({ plan: planWith((e) => { e.targets[1] = [0, 0.4, 0]; }) }), 'invalid_field', 'plan.exercises[0].targets[1]', 'targets[1] past the base rotation (0.72 rad > 0.5)'],
      [sessionBody({ plan: planWith((e) => { e.targets[0] = [0.1, 0]; }) }), 'invalid_field', 'plan.exercises[0].targets[0]', 'targets[0] with 2 coordinates'],
      [sessionBody({ plan: planWith((e) => { e.start = [0, 0, -0.25]; }) }), 'invalid_field', 'plan.exercises[0].start', 'start below the workspace'],
      [sessionBody({ plan: planWith((e) => { e.targets = []; }) }), 'invalid_field', 'plan.exercises[0].targets', 'no targets'],
      [sessionBody({ plan: planWith((e) => { delete e.targets; }) }), 'missing_field', 'plan.exercises[0].targets', 'targets missing'],
      [sessionBody({ plan: planWith((e) => { delete e.kind; }) }), 'missing_field', 'plan.exercises[0].kind', 'kind missing'],
      [sessionBody({ plan: planWith((e) => { e.kind = 'zigzag'; }) }), 'invalid_field', 'plan.exercises[0].kind', 'kind "zigzag"'],
      [sessionBody({ plan: planWith((e) => { e.mode = 'telepathic'; }) }), 'invalid_field', 'plan.exercises[0].mode', 'mode "telepathic"'],
      [sessionBody({ plan: planWith((e) => { e.repetitions = 1.5; }) }), 'invalid_field', 'plan.exercises[0].repetitions', 'repetitions 1.5'],
      [sessionBody({ plan: planWith((e) => { e.repetitions = 101; }) }), 'invalid_field', 'plan.exercises[0].repetitions', 'repetitions 101'],
      [sessionBody({ plan: planWith((e) => { e.stiffness_n_per_m = 6000; }) }), 'invalid_field', 'plan.exercises[0].stiffness_n_per_m', 'stiffness 6000'],
      [sessionBody({ plan: planWith((e) => { e.force_cap_n = 0.5; }) }), 'invalid_field', 'plan.exercises[0].force_cap_n', 'force cap 0.5 N'],
      [sessionBody({ plan: planWith((e) => { e.return_to_start = 'yes'; }) }), 'invalid_field', 'plan.exercises[0].return_to_start', 'return_to_start a string'],
      [sessionBody({ plan: planWith((e) => { e.speed = 2; }) }), 'unknown_field', 'plan.exercises[0].speed', 'an unknown exercise field'],
      [sessionBody({ plan: { exercises: 'all' } }), 'invalid_field', 'plan.exercises', 'exercises not an array'],
      [sessionBody({ patient_model: { strength: 2, seed: 7 } }), 'invalid_field', 'patient_model.strength', 'strength 2'],
      [sessionBody({ patient_model: { strength: 0, seed: -1 } }), 'invalid_field', 'patient_model.seed', 'seed -1'],
      [sessionBody({ patient_model: { strength: 0, seed: 7, weight_support: 1.5 } }), 'invalid_field', 'patient_model.weight_support', 'weight_support 1.5'],
      [sessionBody({ pacing: 'warp' }), 'invalid_field', 'pacing', 'pacing "warp"'],
      [sessionBody({ patient_id: 'one' }), 'invalid_field', 'patient_id', 'patient_id a string'],
      [sessionBody({ colour: 'red' }), 'unknown_field', 'colour', 'an unknown top-level field'],
    ];
    const noPatient = sessionBody();
    delete noPatient.patient_id;
    cases.push([noPatient, 'missing_field', 'patient_id', 'patient_id missing']);
    const noPlan = sessionBody();
    delete noPlan.plan;
    cases.push([noPlan, 'missing_field', 'plan', 'plan missing']);

    for (const [body, code, field, what] of cases) {
      expectError(await server.post('/api/sessions', body), 422, code, field, `POST /api/sessions, ${what}`);
    }
  });

  test('unknown ids, routes and methods → 404 / 405', async () => {
    const gets = [
      '/api/patients/999999', '/api/patients/999999/sessions', '/api/patients/abc',
      '/api/sessions/999999', '/api/sessions/999999/trials', '/api/sessions/999999/events',
      '/api/sessions/999999/telemetry?format=csv', '/api/sessions/abc', '/api/nothing-here',
    ];
    for (const p of gets) expectError(await server.get(p), 404, 'not_found', undefined, `GET ${p}`);
    for (const cmd of ['start', 'pause', 'resume', 'stop', 'estop']) {
      expectError(await server.request('POST', `/api/sessions/999999/${cmd}`), 404, 'not_found', undefined, `POST /api/sessions/999999/${cmd}`);
    }
    await assert.rejects(server.openWs(`/ws/sessions/999999`), (e) => {
      assert.equal(e.statusCode, 404, `WS /ws/sessions/999999: expected the upgrade refused with 404, got ${e.statusCode ?? e.message}`);
      return true;
    });
    expectError(await server.request('DELETE', '/api/patients'), 405, 'method_not_allowed', undefined, 'DELETE /api/patients');
    expectError(await server.request('PUT', `/api/sessions/${idle.id}`, { json: {} }), 405, 'method_not_allowed', undefined, 'PUT /api/sessions/{id}');
    expectError(await server.request('GET', `/api/sessions/${idle.id}/start`), 405, 'method_not_allowed', undefined, 'GET /api/sessions/{id}/start');
  });

  test('telemetry format other than csv → 422 naming format', async () => {
    expectError(await server.get(`/api/sessions/${completed.id}/telemetry?format=json`), 422, 'invalid_field', 'format',
                'GET telemetry?format=json');
  });

  test('invalid state changes → 409 invalid_transition', async () => {
    const started = await command(server, spare.id, 'start');
    assert.ok(['running', 'completed'].includes(started.state), `start: expected running, got ${started.state}`);
    expectError(await server.request('POST', `/api/sessions/${spare.id}/start`), 409, 'invalid_transition', undefined, 'POST start a second time');
    await waitForState(server, spare.id, 'completed', 30_000);
    expectError(await server.request('POST', `/api/sessions/${spare.id}/start`), 409, 'invalid_transition', undefined, 'POST start on a completed session');
    for (const cmd of ['resume', 'pause', 'stop', 'estop']) {
      expectError(await server.request('POST', `/api/sessions/${completed.id}/${cmd}`), 409, 'invalid_transition', undefined,
                  `POST ${cmd} on a completed session`);
    }
    for (const cmd of ['pause', 'resume', 'estop']) {
      expectError(await server.request('POST', `/api/sessions/${idle.id}/${cmd}`), 409, 'invalid_transition', undefined,
                  `POST ${cmd} on a created session`);
    }
  });

  test('a body over 1 MiB → 413 body_too_large; just under 1 MiB is read and validated (422)', async () => {
    const big = JSON.stringify({ display_name: 'BIG', notes: 'n'.repeat(2 * MiB) });
    const res = await server.request('POST', '/api/patients', { body: big, headers: { 'Content-Type': 'application/json' } });
    expectError(res, 413, 'body_too_large', undefined, 'POST /api/patients with a 2 MiB body');

    const under = JSON.stringify({ display_name: 'BIG', notes: 'n'.repeat(MiB - 200) });
    assert.ok(Buffer.byteLength(under) < MiB, 'test set-up: expected the body under 1 MiB');
    expectError(await server.request('POST', '/api/patients', { body: under, headers: { 'Content-Type': 'application/json' } }),
                422, 'invalid_field', 'notes', 'POST /api/patients with a body just under 1 MiB and notes too long');

    const bigSession = JSON.stringify({ ...sessionBody(), pad: 'x'.repeat(2 * MiB) });
    expectError(await server.request('POST', '/api/sessions', { body: bigSession, headers: { 'Content-Type': 'application/json' } }),
                413, 'body_too_large', undefined, 'POST /api/sessions with a 2 MiB body');

    expectJson(await server.get('/healthz'), 200, 'GET /healthz after the oversized bodies');
  });

  test('nothing stored changed: patient, sessions, trials, telemetry and the patient count are as before', async () => {
    const after1 = await snapshot();
    for (const k of Object.keys(before1)) {
      assert.deepEqual(after1[k], before1[k], `after the bad requests: expected ${k} unchanged`);
    }
    assert.equal(after1.patients.patients.length, 1, `after the bad requests: expected still 1 patient, got ${after1.patients.patients.length}`);
  });
});

// 60,000 levels: 120 KB of brackets, or 360 KB of {"a": … }, well under the 1 MiB body limit;
// before the depth limit this overflowed an io thread's stack.
const DEEP = 60_000;
const deepArrays = (n = DEEP) => '['.repeat(n) + ']'.repeat(n);
const deepObjects = (n = DEEP) => '{"a":'.repeat(n - 1) + '{}' + '}'.repeat(n - 1);
const LIMIT_MESSAGE = /nested deeper than the limit of 64 levels/;

describe('hostile JSON: nesting beyond 64 levels and repeated keys are refused', () => {
  let tmp;
  let server;
  let patient;

  const raw = (p, body, opts = {}) => server.request('POST', p, { ...opts, body, headers: { 'Content-Type': 'application/json' } });

  before(async () => {
    tmp = makeTempDir('bead-it-hostile-');
    server = await startServer({ dbPath: path.join(tmp.dir, 'bead.db'), dir: tmp.dir });
    patient = await createPatient(server, { display_name: 'DEEP-1' });
  });

  after(async () => {
    if (server) {
      const exit = await server.stop();
      assert.equal(exit.killed, false, `expected bead serve to exit within 5 s of SIGTERM; it had to be killed. Log:\n${server.logTail()}`);
    }
    tmp?.cleanup();
  });

  test('a body nested 60,000 levels deep in a field → 400 malformed_json naming the limit; the server and a realtime session go on', async () => {
    // A long realtime session, running (and watched) while the deep bodies arrive.
    const plan = clone(DEMO_PLAN);
    plan.exercises[0].repetitions = 40;
    const rt = await createSession(server, patient.id, { pacing: 'realtime', plan });
    const ws = await server.openWs(`/ws/sessions/${rt.id}`);
    try {
      await command(server, rt.id, 'start');
      const live = await waitForState(server, rt.id, 'running', 10_000);

      const bodies = [
        ['arrays in notes', `{"display_name": "DEEP-2", "notes": ${deepArrays()}}`],
        ['objects in notes', `{"display_name": "DEEP-2", "notes": ${deepObjects()}}`],
        // A choice's error quotes the value it got: once the whole value, serialised recursively.
        ['arrays in affected_side', `{"display_name": "DEEP-2", "affected_side": ${deepArrays()}}`],
        ['unterminated arrays in display_name', `{"display_name": ${'['.repeat(DEEP)}`],
        ['65 levels', `{"display_name": "DEEP-2", "notes": ${deepArrays(64)}}`],
      ];
      for (const [what, body] of bodies) {
        assert.ok(Buffer.byteLength(body) < MiB, `test set-up: ${what} must stay under 1 MiB`);
        const err = expectError(await raw('/api/patients', body), 400, 'malformed_json', undefined, `POST /api/patients, ${what}`);
        assert.match(err.message, LIMIT_MESSAGE, `POST /api/patients, ${what}: the message should name the limit`);
        assert.ok(err.message.length < 200, `POST /api/patients, ${what}: expected a short message, got ${err.message.length} characters`);
      }
      // At once, on every io thread.
      const deepKind = (i) => `{"patient_id": ${patient.id}, "plan": {"exercises": [{"kind": ${i % 4 < 2 ? deepArrays() : deepObjects()}}]}}`;
      const all = await Promise.all(Array.from({ length: 8 }, (_, i) =>
        i % 2 ? raw('/api/sessions', deepKind(i)) : raw('/api/patients', `{"affected_side": ${i % 4 < 2 ? deepArrays() : deepObjects()}}`)));
      all.forEach((res, i) => expectError(res, 400, 'malformed_json', undefined, `deep body ${i} of 8 sent at once`));
      // 64 levels is within the limit: read and validated (notes must be a string).
      expectError(await raw('/api/patients', `{"display_name": "DEEP-2", "notes": ${deepArrays(63)}}`), 422, 'invalid_field', 'notes',
                  'POST /api/patients with notes 63 levels deep (64 with the body)');

      expectJson(await server.get('/healthz'), 200, 'GET /healthz after the deep bodies');
      const after1 = await getSession(server, rt.id);
      assert.equal(after1.state, 'running', `realtime session after the deep bodies: expected "running", got ${after1.state}`);
      assert.ok(after1.t_s > live.t_s, `realtime session: expected t_s to advance past ${live.t_s}, got ${after1.t_s}`);
      const seen = ws.messages.length;
      await ws.waitFor((d) => d?.type === 'telemetry', { from: seen, what: 'telemetry after the deep bodies' });
      const patients = expectJson(await server.get('/api/patients'), 200, 'GET /api/patients');
      assert.deepEqual(patients.patients.map((p) => p.display_name), ['DEEP-1'], 'no patient was created by the refused bodies');
      await command(server, rt.id, 'stop');
    } finally {
      await ws.close();
    }
  });

  test('WebSocket commands: deep, repeated-key, non-string and unknown commands each get an error reply; the session goes on', async () => {
    const plan = clone(DEMO_PLAN);
    plan.exercises[0].repetitions = 40;
    const rt = await createSession(server, patient.id, { pacing: 'realtime', plan });
    await command(server, rt.id, 'start');
    await waitForState(server, rt.id, 'running', 10_000);
    const ws = await server.openWs(`/ws/sessions/${rt.id}`);
    try {
      const sendRaw = async (text) => {
        const from = ws.messages.length;
        ws.socket.send(text);
        return (await ws.waitFor((d) => d?.type === 'command_result', { from, what: `the reply to ${text.slice(0, 40)}` })).data;
      };
      const cases = [
        // Within the 64 KiB a WebSocket message may have.
        ['nested 30,000 levels', `{"command": ${'['.repeat(30_000)}${']'.repeat(30_000)}}`, 'malformed_json', LIMIT_MESSAGE],
        ['a repeated key', '{"command": "pause", "command": "estop"}', 'malformed_json', /duplicate key/],
        ['a number', '{"command": 3}', 'invalid_field', /must be a string/],
        ['an object', '{"command": {"estop": true}}', 'invalid_field', /must be a string/],
        ['not JSON', 'estop', 'malformed_json', /not valid JSON/],
        ['an unknown command', '{"command": "halt"}', 'invalid_field', /one of start, pause, resume, stop, estop/],
      ];
      for (const [what, text, code, message] of cases) {
        const reply = await sendRaw(text);
        assert.equal(reply.ok, false, `${what}: ${JSON.stringify(reply)}`);
        assert.equal(reply.error.code, code, `${what}: ${JSON.stringify(reply.error)}`);
        assert.match(reply.error.message, message, what);
        assert.ok(reply.error.message.length < 300, `${what}: a short message`);
      }
      assert.equal((await getSession(server, rt.id)).state, 'running', 'none of them stopped the session');
      const estop = await sendRaw('{"command": "estop"}');
      assert.equal(estop.ok, true, JSON.stringify(estop));
      assert.equal((await getSession(server, rt.id)).state, 'aborted');
    } finally {
      await ws.close();
    }
  });

  test('a repeated key → 400 malformed_json naming it: a login does not take the last "username"', async () => {
    const login = await server.request('POST', '/api/auth/login', {
      auth: false,
      body: `{"username": "nobody", "username": "admin", "password": ${JSON.stringify(server.adminPassword)}}`,
      headers: { 'Content-Type': 'application/json' },
    });
    const err = expectError(login, 400, 'malformed_json', undefined, 'POST /api/auth/login with "username" twice');
    assert.match(err.message, /duplicate key "username"/, `login with "username" twice: ${err.message}`);
    assert.equal(login.json.token, undefined, 'login with "username" twice: expected no token');

    const nested = expectError(await raw('/api/sessions', `{"patient_id": ${patient.id}, "plan": {"exercises": [{"kind": "point_to_point", "kind": "fork"}]}}`),
                               400, 'malformed_json', undefined, 'POST /api/sessions with "kind" twice in an exercise');
    assert.match(nested.message, /duplicate key "kind" in plan\.exercises\[0\]/, `nested duplicate: ${nested.message}`);
    expectError(await raw('/api/patients', '{"display_name": "A", "display_name": "B"}'), 400, 'malformed_json', undefined,
                'POST /api/patients with "display_name" twice');
    // The same key in different objects is fine: "kind" three times here.
    const part = { kind: 'min_jerk', from: [0, 0, 0], to: [0.1, 0, 0], duration_s: 1 };
    expectJson(await server.post('/api/trajectories/preview', { spec: { kind: 'superposition', components: [part, part] } }),
               200, 'POST /api/trajectories/preview with "kind" in the spec and in each component');
    expectJson(await server.get('/healthz'), 200, 'GET /healthz after the repeated keys');
  });

  test('the command line: a plan or spec file nested 60,000 levels deep or with a repeated key exits 2 with a clear message', () => {
    const deepPlan = path.join(tmp.dir, 'deep-plan.json');
    fs.writeFileSync(deepPlan, `{"exercises": ${deepArrays()}}`);
    const sim = runBead(['simulate', '--plan', deepPlan]);
    assert.equal(sim.signal, null, `bead simulate on a deep plan: killed by ${sim.signal}; stderr: ${sim.stderr.slice(0, 500)}`);
    assert.equal(sim.status, 2, `bead simulate on a deep plan: expected exit 2, got ${sim.status}; stderr: ${sim.stderr.slice(0, 500)}`);
    assert.equal(sim.stdout, '');
    assert.match(sim.stderr, LIMIT_MESSAGE, `bead simulate on a deep plan: ${sim.stderr.slice(0, 500)}`);
    assert.ok(sim.stderr.includes(deepPlan), `bead simulate: stderr should name the file: ${sim.stderr.slice(0, 500)}`);
    assert.ok(sim.stderr.length < 500, `bead simulate: expected a short message, got ${sim.stderr.length} characters`);

    const spec = runBead(['trajectory', '--spec', '-'], deepObjects());
    assert.equal(spec.signal, null, `bead trajectory on a deep spec: killed by ${spec.signal}`);
    assert.equal(spec.status, 2, `bead trajectory on a deep spec: expected exit 2, got ${spec.status}; stderr: ${spec.stderr.slice(0, 500)}`);
    assert.match(spec.stderr, LIMIT_MESSAGE);
    assert.match(spec.stderr, /spec from standard input/);

    const twice = path.join(tmp.dir, 'twice.json');
    fs.writeFileSync(twice, JSON.stringify(DEMO_PLAN).replace('"mode":"passive"', '"mode":"passive","mode":"active"'));
    const dup = runBead(['simulate', '--plan', twice]);
    assert.equal(dup.status, 2, `bead simulate on a plan with "mode" twice: expected exit 2, got ${dup.status}; stderr: ${dup.stderr}`);
    assert.match(dup.stderr, /duplicate key "mode" in exercises\[0\]/, `bead simulate on a plan with "mode" twice: ${dup.stderr}`);
  });
});
