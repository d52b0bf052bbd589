// Graceful shutdown (issue 10): SIGTERM while a realtime session runs and is watched. The
// server stops the session safely (the robot braked and disabled, state "stopped"), tells the
// live view, commits the telemetry to the end of the run-out and exits 0; started again on the
// same file, it shows the session stopped (not interrupted) with every sample up to its end.
// Its log is one logfmt line per event.
import { describe, test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import path from 'node:path';

import { startServer, makeTempDir } from './lib/server.mjs';
import {
  expectJson, createPatient, createSession, command, getSession, getCsv, parseCsv, sleep,
} from './lib/bead.mjs';

const LOG_LINE = /^time=\d{4}-\d\d-\d\dT\d\d:\d\d:\d\d\.\d{3}Z level=(debug|info|warn|error) event=[a-z_]+( |$)/;

describe('shutdown: SIGTERM during a realtime session', () => {
  let tmp;
  let dbPath;
  let server;

  before(() => {
    tmp = makeTempDir('bead-it-shutdown-');
    dbPath = path.join(tmp.dir, 'bead.db');
  });

  after(async () => {
    if (server?.running) await server.stop();
    tmp?.cleanup();
  });

  test('the session ends "stopped" with its telemetry to the end, the process exits 0', async (t) => {
    server = await startServer({ dbPath, dir: tmp.dir });
    const patient = await createPatient(server, { display_name: 'SHUTDOWN-1' });
    const s = await createSession(server, patient.id, { pacing: 'realtime' });
    const ws = await server.openWs(`/ws/sessions/${s.id}`);
    await command(server, s.id, 'start');
    let live;
    do {
      await sleep(50);
      live = await getSession(server, s.id);
      assert.equal(live.state, 'running', `expected the session running, got ${live.state}`);
    } while (live.t_s < 1.2);

    const exit = await server.stop(); // SIGTERM; SIGKILL after 5 s
    assert.equal(exit.killed, false, `bead serve did not exit within 5 s of SIGTERM. Log:\n${server.logTail()}`);
    assert.equal(exit.code, 0, `expected exit status 0 after SIGTERM, got ${JSON.stringify(exit)}. Log:\n${server.logTail()}`);
    const stopped = await ws.waitFor((d) => d.type === 'state' && d.state === 'stopped', { what: 'the "stopped" state frame', timeoutMs: 1000 });
    assert.ok(stopped.data.t_s >= live.t_s, `the stop came after t_s ${live.t_s}: ${JSON.stringify(stopped.data)}`);
    await ws.close();

    const log = server.log();
    const events = log.split('\n').filter((l) => l.includes(' event='));
    for (const line of events) assert.match(line, LOG_LINE, `a log line not in logfmt: ${line}`);
    assert.ok(events.some((l) => / event=listening .*url=http:\/\/127\.0\.0\.1:\d+/.test(l)), `a listening event:\n${log}`);
    assert.ok(events.some((l) => / event=shutdown signal=SIGTERM/.test(l)), `a shutdown event:\n${log}`);
    assert.ok(events.some((l) => / event=stopped sessions_stopped=1 /.test(l)), `a stopped event naming one session:\n${log}`);

    server = await startServer({ dbPath, dir: tmp.dir });
    const after = await getSession(server, s.id);
    assert.equal(after.state, 'stopped', `after the restart: expected "stopped" (not interrupted), got ${after.state}`);
    assert.ok(after.ended_at, 'ended_at is set');
    assert.ok(after.t_s >= live.t_s && after.t_s < live.t_s + 2, `end t_s ${after.t_s} after ${live.t_s}`);
    assert.ok(!server.log().includes('event=sessions_interrupted'), 'no session was left to mark interrupted');

    const csv = parseCsv((await getCsv(server, s.id)).text);
    const T = csv.col('t_s');
    const STATE = csv.col('state');
    const rows = csv.rows;
    assert.equal(Number(rows[0][T]), 0, 'the telemetry starts at t_s 0');
    for (let i = 1; i < rows.length; i++) {
      const d = Number(rows[i][T]) - Number(rows[i - 1][T]);
      if (Math.abs(d - 0.001) > 1e-6) assert.fail(`telemetry row ${i + 1}: expected a step of 0.001 s, got ${d} (a gap)`);
    }
    const last = rows[rows.length - 1];
    const stoppedRows = rows.filter((r) => r[STATE] === 'stopped');
    t.diagnostic(`stopped at t_s ${after.t_s}; ${rows.length} samples, the last at ${last[T]} (${stoppedRows.length} in the run-out)`);
    assert.equal(last[STATE], 'stopped', 'the last sample is of the stopped, braked robot');
    // The run-out: 0.2 s of telemetry after the stop, all of it stored.
    assert.ok(Math.abs(Number(last[T]) - (after.t_s + 0.199)) < 0.0015, `the last sample at ${last[T]}, expected the end of the 0.2 s run-out after ${after.t_s}`);
    assert.ok(stoppedRows.length >= 199 && stoppedRows.length <= 201, `expected 200 run-out samples, got ${stoppedRows.length}`);
    for (const r of stoppedRows) {
      for (const c of ['cmd_fx_n', 'cmd_fy_n', 'cmd_fz_n']) {
        assert.equal(Number(r[csv.col(c)]), 0, `after the stop the robot commands no force (${c} at t_s ${r[T]})`);
      }
    }
    const events2 = expectJson(await server.get(`/api/sessions/${s.id}/events`), 200, 'GET events').events;
    const states = events2.filter((e) => e.kind === 'state_changed').map((e) => e.state);
    assert.deepEqual(states, ['running', 'stopped'], 'state changes');
  });
});
