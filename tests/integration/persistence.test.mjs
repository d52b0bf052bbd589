// Everything is in the SQLite file: restart the server on the same file and read it all back;
// a session running when the server is killed (SIGKILL) is "interrupted" after the restart,
// with its finished trials (and their metrics) and its telemetry up to about 0.25 s before the
// kill kept, and `bead check` finds the file as the kill left it sound.
import { describe, test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';

import { startServer, makeTempDir } from './lib/server.mjs';
import {
  expectJson, createPatient, createSession, command, getSession, waitForState, getCsv, parseCsv,
  sha256, sleep, waitForSettled, runBead,
} from './lib/bead.mjs';

async function snapshot(server, patientId, sessionId) {
  const get = async (p) => expectJson(await server.get(p), 200, `GET ${p}`);
  const csv = await getCsv(server, sessionId);
  return {
    patient: await get(`/api/patients/${patientId}`),
    patients: await get('/api/patients'),
    patientSessions: await get(`/api/patients/${patientId}/sessions`),
    session: await get(`/api/sessions/${sessionId}`),
    trials: await get(`/api/sessions/${sessionId}/trials`),
    events: await get(`/api/sessions/${sessionId}/events`),
    csvHash: sha256(csv.raw),
    csvLines: csv.text.split('\n').filter((l) => l.length).length,
  };
}

describe('persistence: restart on the same SQLite file', () => {
  let tmp;
  let dbPath;
  let server; // the one currently running
  let before1;
  let after1; // as read back after the first restart
  let patient;
  let done;

  before(() => {
    tmp = makeTempDir('bead-it-persist-');
    dbPath = path.join(tmp.dir, 'bead.db');
  });

  after(async () => {
    if (server?.running) await server.stop();
    tmp?.cleanup();
  });

  test('a completed fast session reads back identical after a SIGTERM restart', async () => {
    server = await startServer({ dbPath, dir: tmp.dir });
    patient = await createPatient(server, { display_name: 'PERSIST-1', birth_year: 1961, affected_side: 'right', notes: 'ischaemic, 2026-10' });
    const s = await createSession(server, patient.id, { pacing: 'fast' });
    await command(server, s.id, 'start');
    await waitForState(server, s.id, 'completed', 30_000);
    done = await waitForSettled(server, s.id);
    before1 = await snapshot(server, patient.id, s.id);
    assert.equal(before1.trials.trials.length, 8, `before restart: expected 8 trials, got ${before1.trials.trials.length}`);
    assert.ok(before1.csvLines > 15000, `before restart: expected the full-rate telemetry (> 15000 lines), got ${before1.csvLines}`);

    const exit = await server.stop();
    assert.equal(exit.killed, false, `expected bead serve to exit within 5 s of SIGTERM; it had to be killed. Log:\n${server.logTail()}`);
    assert.ok(exit.code === 0 || exit.signal === 'SIGTERM', `SIGTERM: expected a clean exit (code 0), got code ${exit.code}, signal ${exit.signal}`);
    assert.ok(fs.existsSync(dbPath), `expected the database file ${dbPath} to exist`);

    server = await startServer({ dbPath, dir: tmp.dir });
    after1 = await snapshot(server, patient.id, s.id);
    for (const k of Object.keys(before1)) {
      assert.deepEqual(after1[k], before1[k], `after restart: expected ${k} identical to before the restart`);
    }

    const next = await createPatient(server, { display_name: 'PERSIST-2' });
    assert.ok(next.id !== patient.id, `after restart: expected a new patient id, got ${next.id} again`);
    const list = expectJson(await server.get('/api/patients'), 200, 'GET /api/patients');
    assert.equal(list.patients.length, 2, `after restart: expected 2 patients, got ${list.patients.length}`);
  });

  test('a realtime session killed (SIGKILL) after two trials is "interrupted" after the restart, with its trials, its telemetry to the kill and a sound file', async (t) => {
    assert.ok(server?.running, 'expected the server of the previous test to be running');
    const rt = await createSession(server, patient.id, { pacing: 'realtime' });
    await command(server, rt.id, 'start');
    let live;
    const deadline = Date.now() + 15_000;
    do {
      await sleep(50);
      live = await getSession(server, rt.id);
      assert.equal(live.state, 'running', `realtime session: expected "running", got ${live.state}`);
      assert.ok(Date.now() < deadline, `realtime session: expected 2 finished trials within 15 s, got ${live.trials_completed} at t_s ${live.t_s}`);
    } while (live.trials_completed < 2);
    await sleep(300); // into the third trial, and the second trial's commit (~100 ms batches)
    const trialsBeforeKill = expectJson(await server.get(`/api/sessions/${rt.id}/trials`), 200, 'GET trials before the kill').trials;
    const tBeforeKill = (await getSession(server, rt.id)).t_s; // the last session time reported
    const exit = await server.kill('SIGKILL');
    assert.equal(exit.signal, 'SIGKILL', `expected the server killed by SIGKILL, got ${JSON.stringify(exit)}`);

    // The file as the kill left it (WAL not checkpointed) is sound; the check only reads it.
    const check = runBead(['check', '--db', dbPath]);
    assert.equal(check.status, 0, `bead check --db after the SIGKILL: expected exit 0, got ${check.status}\nstdout: ${check.stdout}\nstderr: ${check.stderr}`);
    assert.equal(JSON.parse(check.stdout).integrity, 'ok', `bead check after the SIGKILL: ${check.stdout}`);

    server = await startServer({ dbPath, dir: tmp.dir });
    const s = await getSession(server, rt.id);
    assert.equal(s.state, 'interrupted', `after a SIGKILL during the session: expected state "interrupted", got ${JSON.stringify(s.state)}`);

    // Every trial finished (and stored) before the kill is there, with its metrics.
    const trials = expectJson(await server.get(`/api/sessions/${rt.id}/trials`), 200, 'GET trials after the restart').trials;
    assert.ok(trialsBeforeKill.length >= 2, `before the kill: expected at least 2 stored trials, got ${trialsBeforeKill.length}`);
    assert.deepEqual(trials.slice(0, trialsBeforeKill.length), trialsBeforeKill,
                     'interrupted session: expected every trial stored before the kill, unchanged');
    trials.forEach((tr, i) => {
      assert.equal(tr.index, i, `interrupted session: expected trial indices 0, 1, 2, …; trial ${i} has index ${tr.index}`);
      assert.ok(tr.metrics && Object.keys(tr.metrics).length > 0 && !tr.metrics.error,
                `interrupted session trial ${i}: expected its movement metrics, got ${JSON.stringify(tr.metrics)}`);
      assert.ok(tr.analysis_version >= 1, `interrupted session trial ${i}: expected analysis_version >= 1, got ${tr.analysis_version}`);
    });

    const csv = parseCsv((await getCsv(server, rt.id)).text);
    assert.ok(csv.rows.length > 0, 'interrupted session: expected its telemetry up to the kill to be kept, got no rows');
    const T = csv.col('t_s');
    const last = Number(csv.rows[csv.rows.length - 1][T]);
    const lossMs = (tBeforeKill - last) * 1000;
    const note = `SIGKILL at reported t_s ${tBeforeKill.toFixed(3)} s: telemetry kept to ${last.toFixed(3)} s, ` +
                 `${Math.round(lossMs)} ms lost (${csv.rows.length} rows)`;
    t.diagnostic(note);
    // ~100 ms batches and 100-sample blocks: at most about two batch intervals are lost.
    assert.ok(lossMs <= 250, `interrupted session: expected the telemetry to end at most 250 ms before the last ` +
              `reported session time ${tBeforeKill}, it ends at ${last} (${Math.round(lossMs)} ms lost)`);
    assert.ok(csv.rows.length >= (tBeforeKill - 0.25) * 1000,
              `interrupted session: expected about ${Math.round(tBeforeKill * 1000)} rows (ran to t_s ${tBeforeKill}), at least ` +
              `${Math.round((tBeforeKill - 0.25) * 1000)}, got ${csv.rows.length}`);
    assert.ok(last <= tBeforeKill + 0.5, `interrupted session: expected no samples past the kill (t_s ≈ ${tBeforeKill}), got ${last}`);
    assert.ok(Math.abs(s.t_s - last) < 1e-9, `interrupted session: expected t_s = its last stored sample ${last}, got ${s.t_s}`);
    for (let i = 1; i < csv.rows.length; i++) {
      const d = Number(csv.rows[i][T]) - Number(csv.rows[i - 1][T]);
      if (Math.abs(d - 0.001) > 1e-6) assert.fail(`interrupted session telemetry row ${i + 1}: expected t_s steps of 0.001, got ${d}`);
    }

    expectJson(await server.request('POST', `/api/sessions/${rt.id}/start`), 409, 'POST start on an interrupted session');
    expectJson(await server.request('POST', `/api/sessions/${rt.id}/resume`), 409, 'POST resume on an interrupted session');

    // The completed session survived the kill untouched.
    const again = await snapshot(server, patient.id, done.id);
    for (const k of ['patient', 'session', 'trials', 'events', 'csvHash', 'csvLines']) {
      assert.deepEqual(again[k], after1[k], `after the SIGKILL restart: expected the completed session's ${k} as read after the first restart`);
    }
    const sessions = again.patientSessions.sessions;
    assert.deepEqual(sessions.map((x) => [x.id, x.state]), [[rt.id, 'interrupted'], [done.id, 'completed']],
                     "after the SIGKILL restart: expected the patient's sessions, newest first, with their states");
  });
});
