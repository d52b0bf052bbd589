// GET /metrics (issue 10): the Prometheus text format without a token; control ticks, deadline
// misses and tick timing by worker and by live session; sessions by state; WebSocket clients and
// frames; the writer's queue; HTTP requests by route pattern (never the raw path) and status;
// the e-stop latency.
import { describe, test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import path from 'node:path';

import { startServer, makeTempDir } from './lib/server.mjs';
import { createPatient, createSession, command, getSession, sleep, waitForState } from './lib/bead.mjs';

// {name, labels: {..}, value} for every sample line; asserts the format of every line.
function parseMetrics(text) {
  const samples = [];
  const types = new Map();
  for (const line of text.split('\n')) {
    if (line === '') continue;
    const type = /^# TYPE (\w+) (counter|gauge|histogram|summary)$/.exec(line);
    if (type) {
      types.set(type[1], type[2]);
      continue;
    }
    if (line.startsWith('# HELP ')) continue;
    const m = /^([a-zA-Z_:][a-zA-Z0-9_:]*)(?:\{(.*)\})? (\S+)$/.exec(line);
    assert.ok(m, `not a Prometheus sample line: ${JSON.stringify(line)}`);
    const labels = {};
    if (m[2]) {
      for (const l of m[2].matchAll(/(\w+)="((?:[^"\\]|\\.)*)"/g)) labels[l[1]] = l[2];
    }
    samples.push({ name: m[1], labels, value: Number(m[3]) });
  }
  const find = (name, labels = {}) =>
    samples.filter((s) => s.name === name && Object.entries(labels).every(([k, v]) => s.labels[k] === v));
  const sum = (name, labels) => find(name, labels).reduce((a, s) => a + s.value, 0);
  return { samples, types, find, sum };
}

async function scrape(server) {
  const res = await server.request('GET', '/metrics', { auth: false });
  assert.equal(res.status, 200, `GET /metrics: ${res.status} ${res.text.slice(0, 200)}`);
  assert.match(res.headers['content-type'], /^text\/plain; version=0\.0\.4/);
  return parseMetrics(res.text);
}

describe('metrics: GET /metrics', () => {
  let tmp;
  let server;

  before(async () => {
    tmp = makeTempDir('bead-it-metrics-');
    server = await startServer({ dbPath: path.join(tmp.dir, 'bead.db'), dir: tmp.dir });
  });

  after(async () => {
    if (server) {
      const exit = await server.stop();
      assert.equal(exit.killed, false, `bead serve had to be killed. Log:\n${server.logTail()}`);
    }
    tmp?.cleanup();
  });

  test('every family the issue names, open without a token', async () => {
    const m = await scrape(server);
    for (const [name, type] of Object.entries({
      bead_ticks_total: 'counter', bead_deadline_misses_total: 'counter',
      bead_tick_duration_seconds: 'histogram', bead_tick_lateness_seconds: 'histogram',
      bead_sessions: 'gauge', bead_websocket_clients: 'gauge',
      bead_websocket_frames_sent_total: 'counter', bead_websocket_frames_dropped_total: 'counter',
      bead_writer_queue_samples: 'gauge', bead_writer_overflow_samples_total: 'counter',
      bead_http_requests_total: 'counter', bead_estop_latency_seconds: 'summary',
    })) {
      assert.equal(m.types.get(name), type, `# TYPE ${name} ${type}`);
    }
    for (const state of ['created', 'running', 'paused', 'completed', 'stopped', 'aborted', 'interrupted']) {
      assert.equal(m.find('bead_sessions', { state }).length, 1, `bead_sessions{state="${state}"}`);
    }
    assert.ok(m.find('bead_deadline_misses_total').length >= 1, 'a realtime worker at least');
  });

  test('a watched realtime session: ticks, timing, clients, frames, routes; then an e-stop', async () => {
    const patient = await createPatient(server, { display_name: 'METRICS-1' });
    const s = await createSession(server, patient.id, { pacing: 'realtime' });
    const ws = await server.openWs(`/ws/sessions/${s.id}`);
    await command(server, s.id, 'start');
    await sleep(1500);
    await server.get(`/api/sessions/${s.id}`);
    await server.get('/api/no-such-route');
    await server.request('GET', '/index.html', { auth: false });
    const m = await scrape(server);

    const ticks = m.sum('bead_ticks_total', { pacing: 'realtime' });
    assert.ok(ticks > 1000, `bead_ticks_total (realtime) ${ticks} after 1.5 s at 1 kHz`);
    assert.ok(m.sum('bead_tick_lateness_seconds_count') >= ticks - 5, 'every realtime tick has a lateness');
    const inf = m.sum('bead_tick_duration_seconds_bucket', { le: '+Inf', pacing: 'realtime' });
    assert.equal(inf, m.sum('bead_tick_duration_seconds_count', { pacing: 'realtime' }), '+Inf bucket = count');
    const own = m.find('bead_session_ticks_total', { session: String(s.id) });
    assert.equal(own.length, 1, `bead_session_ticks_total{session="${s.id}"}`);
    assert.ok(own[0].value > 1000, `the session's own ticks: ${own[0].value}`);
    assert.equal(m.find('bead_session_deadline_misses_total', { session: String(s.id) }).length, 1);
    const p99 = m.find('bead_session_tick_lateness_seconds', { session: String(s.id), quantile: '0.99' });
    assert.equal(p99.length, 1, 'the session\'s lateness p99');
    assert.equal(m.sum('bead_sessions', { state: 'running' }), 1, 'one session running');
    assert.equal(m.sum('bead_sessions_live'), 1);
    assert.equal(m.sum('bead_websocket_clients'), 1, 'one live view');
    assert.ok(m.sum('bead_websocket_frames_sent_total') > 50, 'telemetry frames were sent (50 Hz)');

    const route = (method, r, status) => m.sum('bead_http_requests_total', { method, route: r, status: String(status) });
    assert.ok(route('GET', '/api/sessions/{id}', 200) >= 1, 'GET /api/sessions/{id} 200 by its pattern');
    assert.equal(route('POST', '/api/sessions/{id}/start', 200), 1);
    assert.equal(route('GET', '/ws/sessions/{id}', 101), 1, 'the WebSocket upgrade');
    assert.equal(route('GET', 'unmatched', 404), 1, 'an unknown /api path');
    assert.ok(route('GET', 'static', 200) >= 1, 'a dashboard file');
    assert.ok(!m.samples.some((x) => x.name === 'bead_http_requests_total' && /\d/.test(x.labels.route)),
              'no raw path (with an id) as a route label');

    await command(server, s.id, 'estop');
    await waitForState(server, s.id, 'aborted', 5000);
    let after;
    for (let i = 0; i < 40; i++) {
      after = await scrape(server);
      if (after.sum('bead_estop_latency_seconds_count') >= 1) break;
      await sleep(50);
    }
    assert.equal(after.sum('bead_estop_latency_seconds_count'), 1, 'one e-stop measured');
    const worst = after.sum('bead_estop_latency_seconds', { quantile: '1' });
    assert.ok(worst > 0 && worst < 0.2, `e-stop latency ${worst} s`);
    assert.equal(after.find('bead_session_ticks_total', { session: String(s.id) }).length, 0,
                 'an ended session leaves the per-session series');
    assert.equal(after.sum('bead_sessions', { state: 'aborted' }), 1);
    await ws.close();
    const s2 = await getSession(server, s.id);
    assert.equal(s2.state, 'aborted');
  });
});
