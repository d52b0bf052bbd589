// Faults from outside the server while sessions run: the database locked by another process,
// the disk full, floods of reports and exports, and kill -9 while the writer is behind. The
// E-STOP (HTTP and WebSocket) must reach the robot within a fraction of a second through all of
// them, the server must say plainly what is wrong, and nothing committed may be lost.
import { describe, test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { spawn, spawnSync } from 'node:child_process';
import fs from 'node:fs';
import path from 'node:path';
import { performance } from 'node:perf_hooks';

import { startServer, makeTempDir } from './lib/server.mjs';
import {
  createPatient, createSession, command, getSession, waitForState, waitForSettled, getCsv, sleep,
  expectJson, expectError, parseCsv,
} from './lib/bead.mjs';

// Far more than these tests wait: a realtime session that runs until it is stopped.
const LONG_PLAN = Object.freeze({
  exercises: [{
    kind: 'point_to_point', mode: 'passive', targets: [[0.12, 0, 0]], return_to_start: true,
    duration_s: 1.5, repetitions: 100,
  }],
});

// A quick E-STOP is well under this on any machine; before the fix it was 4.5-11 s.
const ESTOP_BOUND_MS = 500;

async function startRealtime(server, patientId) {
  const s = await createSession(server, patientId, { pacing: 'realtime', plan: LONG_PLAN });
  await command(server, s.id, 'start');
  await waitForState(server, s.id, 'running');
  return s;
}

// Another process takes the database's write lock (BEGIN IMMEDIATE) and holds it for `seconds`.
// Resolves once it holds it; `done` resolves when it has let go.
async function lockDatabase(dbPath, seconds) {
  const child = spawn('sqlite3', [dbPath], { stdio: ['pipe', 'pipe', 'pipe'] });
  let out = '';
  const locked = new Promise((resolve, reject) => {
    child.stdout.on('data', (d) => {
      out += d;
      if (out.includes('locked-now')) resolve();
    });
    child.once('exit', (code) => reject(new Error(`sqlite3 exited (${code}) before it held the lock: ${out}`)));
  });
  const done = new Promise((resolve) => child.once('exit', resolve));
  child.stdin.write(`PRAGMA busy_timeout = 10000;\nBEGIN IMMEDIATE;\n.print locked-now\n` +
                    `.shell sleep ${seconds}\nCOMMIT;\n`);
  child.stdin.end();
  await locked;
  return { done };
}

async function timed(fn) {
  const t0 = performance.now();
  const value = await fn();
  return { value, ms: performance.now() - t0 };
}

async function wsEstop(ws) {
  const t0 = performance.now();
  const from = ws.messages.length;
  ws.send({ command: 'estop' });
  const { data } = await ws.waitFor((m) => m.type === 'command_result' && m.command === 'estop',
                                    { from, what: 'the e-stop\'s command_result' });
  return { msg: data, ms: performance.now() - t0 };
}

function metricValue(text, name) {
  const line = text.split('\n').find((l) => l.startsWith(name + ' ') || l.startsWith(name + '{'));
  return line === undefined ? undefined : Number(line.slice(line.lastIndexOf(' ') + 1));
}

// No SQL, no file path, no SQLite wording in what a client is told.
function assertNoInternals(text, what) {
  assert.doesNotMatch(text, /sqlite|SELECT|INSERT|UPDATE |\.db\b|\/tmp\/|\/work\//i,
                      `${what} must not carry SQL text or file paths: ${text.slice(0, 300)}`);
}

describe('faults: the database locked by another process', () => {
  let tmp; let server;
  before(async () => {
    tmp = makeTempDir('bead-it-faults-lock-');
    // The storage watchdog is tested below; here the sessions must outlive the lock.
    server = await startServer({ dir: tmp.dir, args: ['--storage-fault-after-seconds', '60'] });
  });
  after(async () => { await server?.stop(); tmp?.cleanup(); });

  test('HTTP and WebSocket E-STOPs reach the robot at once while API writes wait for the lock', async () => {
    const patient = await createPatient(server);
    const [a, b] = [await startRealtime(server, patient.id), await startRealtime(server, patient.id)];
    const ws = await server.openWs(`/ws/sessions/${b.id}`);
    await ws.waitFor((m) => m.type === 'hello', { what: 'the hello' });

    const lock = await lockDatabase(server.dbPath, 8);
    const pending = [1, 2, 3].map((i) => server.post('/api/patients', { display_name: `WAIT-${i}` }));
    await sleep(300); // the writes now hold the work pool's threads, waiting for the lock

    const http = await timed(() => command(server, a.id, 'estop'));
    assert.equal(http.value.state, 'aborted', 'the HTTP E-STOP answers the safe state');
    assert.ok(http.ms < ESTOP_BOUND_MS, `HTTP E-STOP took ${http.ms.toFixed(1)} ms with the database locked`);

    const viaWs = await wsEstop(ws);
    assert.equal(viaWs.msg.ok, true, JSON.stringify(viaWs.msg));
    assert.ok(viaWs.ms < ESTOP_BOUND_MS, `WebSocket E-STOP took ${viaWs.ms.toFixed(1)} ms with the database locked`);

    const health = await timed(() => server.get('/healthz'));
    assert.equal(health.value.status, 200);
    assert.ok(health.ms < ESTOP_BOUND_MS, `/healthz took ${health.ms.toFixed(1)} ms`);

    await lock.done;
    for (const res of await Promise.all(pending)) {
      // Each write either waited for the lock or gave up after the busy timeout, said plainly.
      if (res.status === 201) continue;
      const err = expectError(res, 500, 'internal_error', undefined, 'a write that gave up');
      assert.match(err.request_id ?? '', /^[0-9a-f]{8}-[0-9a-f]+$/, 'names its request id');
      assert.equal(res.headers['x-request-id'], err.request_id);
      assertNoInternals(res.text, 'a failed write');
      assert.match(server.log(), new RegExp(`request_id=${err.request_id}`), 'the log has the detail');
    }
    for (const s of [a, b]) assert.equal((await waitForSettled(server, s.id)).state, 'aborted');
    const metrics = (await server.get('/metrics')).text;
    const worst = metricValue(metrics, 'bead_estop_latency_seconds{quantile="1"}');
    assert.ok(worst > 0 && worst < ESTOP_BOUND_MS / 1000,
              `bead_estop_latency_seconds shows the e-stops (max ${worst} s)`);
    ws.close();
  });
});

describe('faults: report and export floods', () => {
  let tmp; let server;
  before(async () => {
    tmp = makeTempDir('bead-it-faults-flood-');
    server = await startServer({ dir: tmp.dir });
  });
  after(async () => { await server?.stop(); tmp?.cleanup(); });

  test('a flood of reports and exports is limited before rendering and the E-STOP stays quick', async () => {
    const patient = await createPatient(server);
    const long = await createSession(server, patient.id, { pacing: 'fast', plan: { exercises: [{ ...LONG_PLAN.exercises[0], repetitions: 15 }] } });
    await command(server, long.id, 'start');
    await waitForSettled(server, long.id);
    const live = await startRealtime(server, patient.id);

    const flood = [];
    for (let i = 0; i < 8; ++i) flood.push(server.get(`/api/sessions/${long.id}/report?format=html`));
    for (let i = 0; i < 6; ++i) flood.push(server.get(`/api/sessions/${long.id}/export?format=csv&table=telemetry`));
    await sleep(20);
    const estop = await timed(() => command(server, live.id, 'estop'));
    assert.equal(estop.value.state, 'aborted');
    assert.ok(estop.ms < ESTOP_BOUND_MS, `E-STOP took ${estop.ms.toFixed(1)} ms during the flood`);

    const answers = await Promise.all(flood);
    const busy = answers.filter((r) => r.status === 503);
    assert.ok(answers.every((r) => r.status === 200 || r.status === 503),
              answers.map((r) => r.status).join(','));
    assert.ok(busy.length > 0, `some of 14 requests beyond the limits are refused (got ${answers.map((r) => r.status)})`);
    for (const r of busy) {
      expectError(r, 503, 'busy', undefined, 'a refused report or export');
      assert.ok(Number(r.headers['retry-after']) > 0, 'says when to try again');
    }
    assert.ok(answers.some((r) => r.status === 200 && /<html/i.test(r.text)), 'reports within the limit are made');
  });
});

// A small file system that the test can fill, when this machine lets it mount one (root).
function mountSmallFs(dir, size) {
  if (process.getuid() !== 0) return false;
  return spawnSync('mount', ['-t', 'tmpfs', '-o', `size=${size}`, 'tmpfs', dir]).status === 0;
}

function fillDisk(dir) {
  const file = path.join(dir, 'filler');
  const fd = fs.openSync(file, 'w');
  const chunk = Buffer.alloc(64 * 1024, 1);
  try {
    for (;;) fs.writeSync(fd, chunk);
  } catch (e) {
    if (e.code !== 'ENOSPC') throw e;
  } finally {
    fs.closeSync(fd);
  }
  return file;
}

describe('faults: the disk full', () => {
  let tmp; let disk; let mounted = false; let server;
  before(() => {
    tmp = makeTempDir('bead-it-faults-disk-');
    disk = path.join(tmp.dir, 'disk'); // the database's; the server's log stays outside it
    fs.mkdirSync(disk);
    mounted = mountSmallFs(disk, '16m');
  });
  after(async () => {
    await server?.stop();
    if (mounted) spawnSync('umount', ['-l', disk]);
    tmp?.cleanup();
  });

  test('running sessions stop safely, /healthz says degraded, and nothing is lost when space returns', async (t) => {
    if (!mounted) {
      t.skip('needs root to mount a small tmpfs');
      return;
    }
    server = await startServer({ dbPath: path.join(disk, 'bead.db'), dir: tmp.dir,
                                 args: ['--storage-fault-after-seconds', '1'] });
    const patient = await createPatient(server);
    const [a, b] = [await startRealtime(server, patient.id), await startRealtime(server, patient.id)];
    await sleep(500);
    const filler = fillDisk(disk);
    const filledAt = performance.now();

    // Stopped by hand during the fault: what the API answers and what GET shows agree.
    const stopped = await command(server, b.id, 'stop');
    assert.equal(stopped.state, 'stopped');
    assert.equal((await getSession(server, b.id)).state, 'stopped', 'GET agrees with the stop');

    let health;
    for (;;) {
      health = await server.get('/healthz');
      if (health.status === 503 || performance.now() - filledAt > 15_000) break;
      await sleep(100);
    }
    const body = expectJson(health, 503, '/healthz with the disk full');
    assert.equal(body.status, 'degraded');
    assert.match(body.reason, /cannot be stored/);
    const s = await getSession(server, a.id);
    assert.equal(s.state, 'stopped', 'the running session was stopped safely');
    assert.match(server.log(), /event=storage_fault/);
    const metrics = (await server.get('/metrics')).text;
    assert.equal(metricValue(metrics, 'bead_storage_degraded'), 1);
    assert.ok(metricValue(metrics, 'bead_storage_faults_total') >= 1);

    const refused = await server.post('/api/patients', { display_name: 'NO-SPACE' });
    if (refused.status >= 500) assertNoInternals(refused.text, 'a write refused for want of space');

    fs.rmSync(filler);
    for (;;) {
      health = await server.get('/healthz');
      if (health.status === 200 || performance.now() - filledAt > 30_000) break;
      await sleep(100);
    }
    assert.equal(health.status, 200, `/healthz ok again once there is space: ${health.text}`);
    assert.match(server.log(), /event=storage_recovered/);

    for (const id of [a.id, b.id]) {
      const settled = await waitForSettled(server, id);
      assert.equal(settled.state, 'stopped');
      const csv = parseCsv((await getCsv(server, id)).text);
      const t = csv.rows.map((r) => Number(r[csv.col('t_s')]));
      assert.ok(t.at(-1) >= settled.t_s, `session ${id}: samples up to its end (${t.at(-1)} s)`);
      const gaps = t.filter((v, i) => i > 0 && v - t[i - 1] > 0.0015);
      assert.equal(gaps.length, 0, `session ${id}: every sample committed once there was space, ` +
                   `no gap (${t.length} samples over ${t.at(-1)} s; gaps at ${gaps.slice(0, 5)})`);
    }
    const events = expectJson(await server.get(`/api/sessions/${a.id}/events`), 200, 'events').events;
    const fault = events.find((e) => e.kind === 'storage_fault');
    assert.ok(fault, `a storage_fault event says why: ${JSON.stringify(events.map((e) => e.kind))}`);
    assert.ok(fault.value >= 1, 'with how long telemetry could not be stored');
  });
});

describe('faults: kill -9 while the writer is behind', () => {
  let tmp;
  before(() => { tmp = makeTempDir('bead-it-faults-kill-'); });
  after(() => tmp?.cleanup());

  test('what was committed before the kill is kept and the session is marked interrupted', async () => {
    const server = await startServer({ dir: tmp.dir, args: ['--storage-fault-after-seconds', '60'] });
    const patient = await createPatient(server);
    const s = await startRealtime(server, patient.id);
    await sleep(1000);
    const lock = await lockDatabase(server.dbPath, 3);
    // Committed before the lock: the writer is behind from here on.
    const committed = spawnSync('sqlite3', ['-readonly', server.dbPath,
      `SELECT count(*) FROM telemetry WHERE session_id = ${s.id}`], { encoding: 'utf8' });
    const blocksBefore = Number(committed.stdout.trim());
    await sleep(1000);
    await server.kill('SIGKILL');
    await lock.done;

    const again = await startServer({ dbPath: server.dbPath, dir: tmp.dir, adminPassword: server.adminPassword });
    try {
      const after = await getSession(again, s.id);
      assert.equal(after.state, 'interrupted');
      const rows = parseCsv((await getCsv(again, s.id)).text).rows;
      assert.ok(blocksBefore > 0, 'some telemetry was committed before the lock');
      assert.ok(rows.length >= blocksBefore * 100,
                `every committed sample is kept (${rows.length} samples, ${blocksBefore} blocks before)`);
    } finally {
      await again.stop();
    }
  });
});
