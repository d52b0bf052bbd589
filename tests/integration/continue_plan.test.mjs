// "Continue plan" against the real server: an ended session that did not run all its trials goes
// on as a new session from the trial it stopped in (POST /api/sessions/{id}/continue, the plan's
// start_at_trial); refused for a session that has not ended or ran every trial; and a plan's
// start_at_trial is checked like any field.
import { describe, test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import path from 'node:path';

import { startServer, makeTempDir } from './lib/server.mjs';
import {
  DEMO_PLAN, LIMP, clone, expectJson, expectError, createPatient, createSession, command,
  getSession, waitForState, waitForSettled, sleep,
} from './lib/bead.mjs';

describe('continue plan', () => {
  let tmp;
  let server;
  let patient;

  before(async () => {
    tmp = makeTempDir('bead-it-continue-');
    server = await startServer({ dbPath: path.join(tmp.dir, 'bead.db'), dir: tmp.dir });
    patient = await createPatient(server, { display_name: 'Continue' });
  });

  after(async () => {
    if (server) await server.stop();
    tmp?.cleanup();
  });

  const continueSession = (id, status = 201) =>
    server.request('POST', `/api/sessions/${id}/continue`).then((res) => (status === 201
      ? expectJson(res, 201, `POST /api/sessions/${id}/continue`)
      : res));

  test('a session that has not ended, or that ran every trial, cannot be continued', async () => {
    const created = await createSession(server, patient.id);
    expectError(await continueSession(created.id, 409), 409, 'invalid_transition', undefined, 'continue a created session');
    await command(server, created.id, 'start');
    await waitForState(server, created.id, ['completed']);
    await waitForSettled(server, created.id);
    const res = await continueSession(created.id, 409);
    const err = expectError(res, 409, 'invalid_transition', undefined, 'continue a completed session');
    assert.match(err.message, /ran all its 8 trials/);
  });

  test('an e-stopped session goes on from the trial it stopped in, and that one again', async () => {
    const first = await createSession(server, patient.id, { pacing: 'realtime' });
    await command(server, first.id, 'start');
    for (let i = 0; i < 200 && (await getSession(server, first.id)).trials_completed < 2; i++) await sleep(50);
    await command(server, first.id, 'estop');
    await waitForSettled(server, first.id);
    const stopped = await getSession(server, first.id);
    const done = stopped.trials_completed;
    assert.ok(done >= 2 && done < 8, `trials done before the E-STOP: ${done}`);

    const next = await continueSession(first.id);
    assert.notEqual(next.id, first.id);
    assert.equal(next.state, 'created', 'the continuation waits to be started');
    assert.equal(next.patient_id, patient.id);
    assert.equal(next.pacing, 'realtime', 'with the pacing of the stopped session');
    assert.deepEqual(next.patient_model, stopped.patient_model, 'and its patient model');
    assert.equal(next.plan.start_at_trial, done, 'the plan starts at the trial the session stopped in');
    assert.deepEqual({ ...next.plan, start_at_trial: 0 }, { ...stopped.plan, start_at_trial: 0 }, 'the same plan otherwise');
    assert.equal(next.trials_total, 8 - done, 'the trials that were left');
    // Its first movement is the one the E-STOP cut short, timed from the session's start.
    const whole = await createSession(server, patient.id);
    assert.deepEqual(next.movements[0].to, whole.movements[done].to, 'the first movement is the stopped one');
    assert.equal(next.movements[0].index, 0);
    assert.equal(next.movements[0].start_s, DEMO_PLAN.exercises[0].rest_s ?? 0.5);

    // Continued again after one more trial: the starts add up.
    await command(server, next.id, 'start');
    for (let i = 0; i < 200 && (await getSession(server, next.id)).trials_completed < 1; i++) await sleep(50);
    await command(server, next.id, 'stop');
    await waitForSettled(server, next.id);
    const more = (await getSession(server, next.id)).trials_completed;
    const third = await continueSession(next.id);
    assert.equal(third.plan.start_at_trial, done + more);
    assert.equal(third.trials_total, 8 - done - more);
  });

  test('a plan\'s start_at_trial must be one of its trials', async () => {
    const plan = clone(DEMO_PLAN);
    plan.start_at_trial = 8;
    const res = await server.post('/api/sessions', { patient_id: patient.id, plan, patient_model: LIMP, pacing: 'fast' });
    const err = expectError(res, 422, undefined, 'plan.start_at_trial', 'start_at_trial past the last trial');
    assert.match(err.message, /the plan has 8 trials: start at one of 0 to 7/);
    plan.start_at_trial = -1;
    expectError(await server.post('/api/sessions', { patient_id: patient.id, plan, patient_model: LIMP }), 422, undefined, 'plan.start_at_trial', 'a negative start_at_trial');
  });
});
