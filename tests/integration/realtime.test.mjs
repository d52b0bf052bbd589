// A realtime session watched over the WebSocket: hello, telemetry at 50 Hz, state frames on
// pause/resume (WebSocket commands and REST), trial frames, then an e-stop over HTTP that
// ends the motion and leaves the session "aborted".
import { describe, test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import path from 'node:path';
import { performance } from 'node:perf_hooks';

import { startServer, makeTempDir } from './lib/server.mjs';
import { openWs } from './lib/ws_client.mjs';
import {
  expectJson, createPatient, createSession, command, getSession, getCsv, parseCsv, sleep, norm,
} from './lib/bead.mjs';

const isType = (type) => (d) => d && d.type === type;
const isState = (state) => (d) => d && d.type === 'state' && d.state === state;
const isResult = (cmd) => (d) => d && d.type === 'command_result' && d.command === cmd;

function checkTelemetryFrame(f, where) {
  const n = f.t_s?.length;
  assert.ok(Array.isArray(f.t_s) && n >= 1, `${where}: expected a non-empty t_s array, got ${JSON.stringify(f).slice(0, 200)}`);
  for (const key of ['hand', 'bead', 'speed_m_per_s', 'force_n', 'trial_index']) {
    assert.ok(Array.isArray(f[key]), `${where}: expected an array "${key}", got ${JSON.stringify(f[key])?.slice(0, 100)}`);
    assert.equal(f[key].length, n, `${where}: expected "${key}" to have as many entries as t_s (${n}), got ${f[key].length}`);
  }
  for (const key of ['hand', 'bead', 'force_n']) {
    for (const v of f[key]) {
      assert.ok(Array.isArray(v) && v.length === 3 && v.every(Number.isFinite),
                `${where}: expected each "${key}" entry to be [x, y, z] numbers, got ${JSON.stringify(v)}`);
    }
  }
  for (const v of f.speed_m_per_s) {
    assert.ok(Number.isFinite(v) && v >= 0, `${where}: expected speed_m_per_s entries to be numbers >= 0, got ${v}`);
  }
  for (const v of f.t_s) assert.ok(Number.isFinite(v), `${where}: expected t_s numbers, got ${v}`);
}

describe('realtime: WebSocket telemetry, pause/resume, e-stop', () => {
  let tmp;
  let server;
  let patient;
  let session;
  let ws;
  let runningAt; // index of the "running" state frame
  let estopResult;

  before(async () => {
    tmp = makeTempDir('bead-it-realtime-');
    server = await startServer({ dbPath: path.join(tmp.dir, 'bead.db'), dir: tmp.dir });
    patient = await createPatient(server, { display_name: 'RT-1' });
    session = await createSession(server, patient.id, { pacing: 'realtime' });
  });

  after(async () => {
    await ws?.close();
    if (server) {
      const exit = await server.stop();
      assert.equal(exit.killed, false, `expected bead serve to exit within 5 s of SIGTERM; it had to be killed. Log:\n${server.logTail()}`);
    }
    tmp?.cleanup();
  });

  test('a WebSocket on an unknown session is refused with 404', async () => {
    await assert.rejects(server.openWs(`/ws/sessions/999999`), (e) => {
      assert.equal(e.statusCode, 404, `WS /ws/sessions/999999: expected the upgrade refused with 404, got ${e.statusCode ?? e.message}`);
      return true;
    });
  });

  test('the first frame is "hello" with the session as in GET', async () => {
    assert.equal(session.pacing, 'realtime', `expected pacing realtime, got ${session.pacing}`);
    const got = await getSession(server, session.id);
    assert.ok(Number.isInteger(got.deadline_misses) && got.deadline_misses >= 0,
              `realtime session: expected deadline_misses (integer >= 0) in GET, got ${JSON.stringify(got.deadline_misses)}`);
    ws = await server.openWs(`/ws/sessions/${session.id}`);
    const hello = await ws.waitFor(() => true, { what: 'the first frame' });
    assert.equal(hello.index, 0, 'expected hello to be the first frame');
    assert.equal(hello.data.type, 'hello', `first frame: expected type "hello", got ${JSON.stringify(hello.data).slice(0, 200)}`);
    assert.equal(hello.data.session?.id, session.id, 'hello.session: expected the session of the URL');
    assert.equal(hello.data.session?.state, 'created', `hello.session.state: expected "created", got ${hello.data.session?.state}`);
    assert.deepEqual(hello.data.session, got, 'hello.session: expected the session as GET /api/sessions/{id} returns it');
  });

  test('while running, telemetry frames arrive at ~50 Hz with consistent arrays and increasing t_s', async () => {
    const from = ws.messages.length;
    const started = await command(server, session.id, 'start');
    assert.equal(started.state, 'running', `POST start: expected state "running", got ${started.state}`);
    runningAt = (await ws.waitFor(isState('running'), { from, what: 'a state frame "running" after start' })).index;

    const first = await ws.waitFor(isType('telemetry'), { from, what: 'a telemetry frame', timeoutMs: 3000 });
    const t0 = first.at;
    await sleep(1100);
    const frames = ws.messages.filter((m) => m.data.type === 'telemetry' && m.at >= t0 && m.at < t0 + 1000);
    assert.ok(frames.length >= 35 && frames.length <= 65,
              `expected 35..65 telemetry frames in 1 s (50 Hz), got ${frames.length}`);

    let prevT = -Infinity;
    const spacing = [];
    const perFrame = [];
    ws.messages.slice(from).filter((m) => m.data.type === 'telemetry').forEach((m, i) => {
      checkTelemetryFrame(m.data, `telemetry frame ${i}`);
      perFrame.push(m.data.t_s.length);
      for (const t of m.data.t_s) {
        assert.ok(t > prevT, `telemetry frame ${i}: expected t_s to increase across frames, got ${prevT} then ${t}`);
        if (prevT > -Infinity) spacing.push(t - prevT);
        prevT = t;
      }
    });
    spacing.sort((a, b) => a - b);
    const median = spacing[Math.floor(spacing.length / 2)];
    assert.ok(Math.abs(median - 0.005) <= 0.0011,
              `telemetry decimated to 200 Hz: expected a median sample spacing of 0.005 s, got ${median}`);
    perFrame.sort((a, b) => a - b);
    const medianPerFrame = perFrame[Math.floor(perFrame.length / 2)];
    assert.ok(medianPerFrame >= 3 && medianPerFrame <= 5,
              `expected about 4 samples per telemetry frame (200 Hz / 50 Hz), got a median of ${medianPerFrame}`);
    const live = await getSession(server, session.id);
    assert.equal(live.state, 'running', `GET while running: expected state "running", got ${live.state}`);
    assert.ok(live.t_s > 0.5 && live.t_s < 3, `GET while running: expected a live t_s of about 1 s, got ${live.t_s}`);
  });

  test('pause and resume over the WebSocket and over REST each send a state frame', async (t) => {
    // pause over WS
    let from = ws.messages.length;
    ws.send({ command: 'pause' });
    const r1 = await ws.waitFor(isResult('pause'), { from, what: 'command_result for pause' });
    assert.equal(r1.data.ok, true, `WS pause: expected ok true, got ${JSON.stringify(r1.data)}`);
    const p1 = await ws.waitFor(isState('paused'), { from, what: 'a state frame "paused" after the WS pause' });
    assert.ok(Number.isFinite(p1.data.t_s), `state frame: expected a numeric t_s, got ${JSON.stringify(p1.data)}`);
    assert.equal((await getSession(server, session.id)).state, 'paused', 'GET after WS pause: expected state "paused"');

    // docs/api.md does not say whether t_s runs on while paused: report it, do not judge it.
    const a = (await getSession(server, session.id)).t_s;
    await sleep(300);
    const b = (await getSession(server, session.id)).t_s;
    t.diagnostic(`while paused for 300 ms, GET t_s went ${a} -> ${b}`);

    // a command that is not allowed now
    from = ws.messages.length;
    ws.send({ command: 'pause' });
    const bad = await ws.waitFor(isResult('pause'), { from, what: 'command_result for a second pause' });
    assert.equal(bad.data.ok, false, `WS pause while paused: expected ok false, got ${JSON.stringify(bad.data)}`);
    assert.equal(bad.data.error?.code, 'invalid_transition',
                 `WS pause while paused: expected error.code "invalid_transition", got ${JSON.stringify(bad.data.error)}`);

    // resume over REST
    from = ws.messages.length;
    const resumed = await command(server, session.id, 'resume');
    assert.equal(resumed.state, 'running', `POST resume: expected state "running", got ${resumed.state}`);
    await ws.waitFor(isState('running'), { from, what: 'a state frame "running" after the REST resume' });

    // pause over REST
    await sleep(200);
    from = ws.messages.length;
    const paused = await command(server, session.id, 'pause');
    assert.equal(paused.state, 'paused', `POST pause: expected state "paused", got ${paused.state}`);
    await ws.waitFor(isState('paused'), { from, what: 'a state frame "paused" after the REST pause' });

    // resume over WS
    from = ws.messages.length;
    ws.send({ command: 'resume' });
    const r2 = await ws.waitFor(isResult('resume'), { from, what: 'command_result for resume' });
    assert.equal(r2.data.ok, true, `WS resume: expected ok true, got ${JSON.stringify(r2.data)}`);
    await ws.waitFor(isState('running'), { from, what: 'a state frame "running" after the WS resume' });

    from = ws.messages.length;
    ws.send({ command: 'start' });
    const r3 = await ws.waitFor(isResult('start'), { from, what: 'command_result for start on a running session' });
    assert.equal(r3.data.ok, false, `WS start while running: expected ok false, got ${JSON.stringify(r3.data)}`);
    assert.equal(r3.data.error?.code, 'invalid_transition', `WS start while running: expected invalid_transition, got ${JSON.stringify(r3.data.error)}`);
  });

  test('a trial frame arrives when the first movement ends', async () => {
    const trial = await ws.waitFor(isType('trial'), { from: runningAt, what: 'a trial frame', timeoutMs: 5000 });
    const t = trial.data.trial;
    assert.equal(t?.index, 0, `trial frame: expected trial 0 first, got ${JSON.stringify(t)}`);
    assert.equal(t.completed, true, 'trial frame: expected trial 0 completed');
    assert.ok(t.tracking_rms_m < 0.005, `trial frame: expected tracking_rms_m < 0.005, got ${t.tracking_rms_m}`);
  });

  test('e-stop over HTTP: 200, "aborted", the commanded force drops to zero at the next tick and the hand stops', async (t) => {
    // E-stop in the middle of a movement, while the hand moves.
    const moving = await ws.waitFor(
      (d) => d.type === 'telemetry' && d.speed_m_per_s.some((v) => v > 0.05),
      { from: ws.messages.length, what: 'a telemetry frame with the hand moving faster than 0.05 m/s', timeoutMs: 6000 });
    assert.ok(moving, 'expected the hand to move');
    const from = ws.messages.length;
    const sentAt = performance.now();
    const res = await server.request('POST', `/api/sessions/${session.id}/estop`);
    const answeredMs = performance.now() - sentAt;
    estopResult = expectJson(res, 200, 'POST estop');
    assert.equal(estopResult.state, 'aborted', `POST estop: expected state "aborted", got ${estopResult.state}`);
    assert.ok(answeredMs < 500, `POST estop: expected an answer within 500 ms, took ${answeredMs.toFixed(0)} ms`);
    const frame = await ws.waitFor(isState('aborted'), { from, what: 'a state frame "aborted" after the e-stop' });

    const after1 = await getSession(server, session.id);
    assert.equal(after1.state, 'aborted', `GET after estop: expected "aborted", got ${after1.state}`);
    expectJson(await server.request('POST', `/api/sessions/${session.id}/resume`), 409, 'POST resume after estop');
    expectJson(await server.request('POST', `/api/sessions/${session.id}/start`), 409, 'POST start after estop');

    const eventsNow = expectJson(await server.get(`/api/sessions/${session.id}/events`), 200, 'GET events').events;
    const abortedAtOnce = eventsNow.some((e) => e.kind === 'state_changed' && e.state === 'aborted');
    // Checked last (below); for the rest, give the DB writer a bounded time.
    let events = eventsNow;
    for (let i = 0; i < 40 && !events.some((e) => e.kind === 'state_changed' && e.state === 'aborted'); i++) {
      await sleep(50);
      events = expectJson(await server.get(`/api/sessions/${session.id}/events`), 200, 'GET events').events;
    }
    const stateEvents = events.filter((e) => e.kind === 'state_changed').map((e) => e.state);
    assert.deepEqual(stateEvents, ['running', 'paused', 'running', 'paused', 'running', 'aborted'],
                     `events: expected the state changes running, paused, running, paused, running, aborted; got ${JSON.stringify(events)}`);
    const aborted = events.find((e) => e.kind === 'state_changed' && e.state === 'aborted');
    const tAbort = aborted.t_s;
    assert.ok(Math.abs(frame.data.t_s - tAbort) < 0.0015, `WS state frame "aborted": expected t_s ${tAbort} as in events, got ${frame.data.t_s}`);

    // The DB writer batches (~100 ms): wait until the telemetry reaches the e-stop.
    let csv;
    const deadline = Date.now() + 5000;
    for (;;) {
      csv = parseCsv((await getCsv(server, session.id)).text);
      const last = csv.rows.length ? Number(csv.rows[csv.rows.length - 1][csv.col('t_s')]) : -1;
      if (last >= tAbort - 0.003) break;
      if (Date.now() > deadline) assert.fail(`telemetry: expected samples up to the e-stop at t_s=${tAbort} within 5 s, last t_s ${last}`);
      await sleep(100);
    }
    await sleep(500); // anything recorded after the e-stop is flushed too
    csv = parseCsv((await getCsv(server, session.id)).text);
    const T = csv.col('t_s');
    const S = csv.col('state');
    const cmd = (r) => [Number(r[csv.col('cmd_fx_n')]), Number(r[csv.col('cmd_fy_n')]), Number(r[csv.col('cmd_fz_n')])];
    const vel = (r) => [Number(r[csv.col('vx_m_per_s')]), Number(r[csv.col('vy_m_per_s')]), Number(r[csv.col('vz_m_per_s')])];

    const runningRows = csv.rows.filter((r) => r[S] === 'running');
    assert.ok(runningRows.length > 1000, `telemetry: expected > 1000 rows with state "running", got ${runningRows.length} (state column values: ${[...new Set(csv.rows.map((r) => r[S]))].join(',')})`);
    const lastRunning = runningRows[runningRows.length - 1];
    const tLastRunning = Number(lastRunning[T]);
    assert.ok(tAbort - tLastRunning >= 0 && tAbort - tLastRunning <= 0.003,
              `e-stop latency: expected the "aborted" event within 3 ms of the last running sample (${tLastRunning}), got t_s ${tAbort}`);
    const vAtEstop = norm(vel(lastRunning));
    assert.ok(norm(cmd(lastRunning)) > 0, 'telemetry: expected a non-zero commanded force while running, before the e-stop');

    const afterRows = csv.rows.filter((r) => Number(r[T]) > tAbort + 1e-9);
    assert.ok(afterRows.length >= 1, `telemetry: expected samples after the e-stop at t_s=${tAbort} showing the device disabled, got none (last t_s ${csv.rows.at(-1)?.[T]})`);
    for (const r of afterRows) {
      const f = cmd(r);
      assert.deepEqual(f, [0, 0, 0], `telemetry at t_s=${r[T]} after the e-stop at ${tAbort}: expected commanded force 0, got ${JSON.stringify(f)}`);
      assert.equal(r[S], 'aborted', `telemetry at t_s=${r[T]} after the e-stop: expected state "aborted", got "${r[S]}"`);
    }
    const lastRow = csv.rows[csv.rows.length - 1];
    const vLast = norm(vel(lastRow));
    assert.ok(vLast <= 0.005 || vLast < 0.5 * vAtEstop,
              `e-stop ends the motion: expected the hand speed to decay from ${vAtEstop.toFixed(4)} m/s at the e-stop ` +
              `to below half of it (or < 5 mm/s) by the last sample (t_s=${lastRow[T]}), got ${vLast.toFixed(4)} m/s`);
    t.diagnostic(`e-stop: answered in ${answeredMs.toFixed(1)} ms; last running sample t_s ${tLastRunning}, "aborted" at ${tAbort}; ` +
                 `${afterRows.length} samples after it; speed ${vAtEstop.toFixed(4)} -> ${vLast.toFixed(4)} m/s`);
    assert.ok(vAtEstop > 0.02, `expected the e-stop to hit a moving hand (speed > 0.02 m/s), got ${vAtEstop}`);

    const state = await getSession(server, session.id);
    assert.equal(state.state, 'aborted', 'the session stays "aborted"');
    // Last, so that the checks above still run: the session record is final at once.
    assert.ok(typeof estopResult.ended_at === 'string', `POST estop reply: expected ended_at to be set, got ${JSON.stringify(estopResult.ended_at)}`);
    assert.ok(typeof after1.ended_at === 'string', `GET right after estop: expected ended_at to be set, got ${JSON.stringify(after1.ended_at)}`);
    assert.ok(abortedAtOnce, `GET events right after the estop reply: expected the state_changed "aborted" event, got ${JSON.stringify(eventsNow)}`);
  });
});
