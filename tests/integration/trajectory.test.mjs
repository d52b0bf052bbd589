// Trajectory specs through the real binary: `bead trajectory --spec FILE|- [--rate HZ]` prints
// only the CSV on stdout (errors on stderr, exit status 2), and POST /api/trajectories/preview
// answers samples plus a summary, or 422 naming the field.
//
// Environment: BEAD_BIN = the bead binary; BEAD_WEB = the web root (defaults to web/ here).
import { describe, test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

import { startServer, makeTempDir } from './lib/server.mjs';
import { expectJson, expectError, runBead as bead } from './lib/bead.mjs';

const HERE = path.dirname(fileURLToPath(import.meta.url));
process.env.BEAD_WEB ??= path.resolve(HERE, '../../web');

const HEADER = 't,x,y,z,vx,vy,vz,ax,ay,az,jx,jy,jz';

const FROM = [0.05, -0.1, 0.02];
const TO = [-0.12, 0.15, 0.1];
const MIN_JERK = Object.freeze({ kind: 'min_jerk', from: FROM, to: TO, duration_s: 1 });
const BAD_B = Object.freeze({
  kind: 'min_jerk', from: [0, 0, 0], to: [0.1, 0, 0], duration_s: 2,
  time_map: { kind: 'quadratic', b_per_s: 5 },
});

const dist = (a, b) => Math.hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);

// Parses the trajectory CSV: asserts the header and that every row is 13 finite numbers.
function parseTrajectoryCsv(text) {
  assert.ok(text.endsWith('\n'), `expected the CSV to end with a newline, got ...${JSON.stringify(text.slice(-40))}`);
  const lines = text.slice(0, -1).split('\n');
  assert.equal(lines[0], HEADER, 'CSV header');
  return lines.slice(1).map((line, i) => {
    const cells = line.split(',');
    assert.equal(cells.length, 13, `row ${i}: expected 13 columns, got ${cells.length}: "${line}"`);
    return cells.map((c) => {
      const v = Number(c);
      assert.ok(c.length > 0 && Number.isFinite(v), `row ${i}: "${c}" is not a finite number in "${line}"`);
      return v;
    });
  });
}

describe('bead trajectory', () => {
  let tmp;
  before(() => {
    tmp = makeTempDir('bead-it-traj-');
  });
  after(() => tmp?.cleanup());

  test('a min_jerk spec on stdin prints only the CSV, 101 rows for 1 s at 100 Hz', () => {
    const r = bead(['trajectory', '--spec', '-', '--rate', '100'], JSON.stringify(MIN_JERK));
    assert.equal(r.status, 0, `exit status; stderr: ${r.stderr}`);
    assert.equal(r.stderr, '', 'stderr should be empty');
    const rows = parseTrajectoryCsv(r.stdout);
    assert.equal(rows.length, 101, 'rows');
    rows.forEach((row, i) => assert.equal(row[0], i / 100, `t of row ${i}`));
    assert.deepEqual(rows[0].slice(1, 4), FROM, 'first position is from');
    assert.deepEqual(rows[100].slice(1, 4), TO, 'last position is to');
    assert.equal(rows[100][0], 1, 'last t is the duration');
    // At rest at both ends (0 or -0: a zero rate times a negative displacement).
    for (const k of [4, 5, 6, 7, 8, 9]) {
      assert.ok(rows[0][k] === 0, `starts at rest: column ${k} is ${rows[0][k]}`);
      assert.ok(rows[100][k] === 0, `ends at rest: column ${k} is ${rows[100][k]}`);
    }

    const D = dist(FROM, TO);
    const mid = rows[50];
    assert.equal(mid[0], 0.5);
    for (let k = 0; k < 3; ++k) {
      const want = FROM[k] + (TO[k] - FROM[k]) / 2;
      assert.ok(Math.abs(mid[1 + k] - want) <= 1e-12,
                `middle position[${k}]: expected ${want} (from + D/2), got ${mid[1 + k]}`);
    }
    const speeds = rows.map((row) => Math.hypot(row[4], row[5], row[6]));
    const peak = Math.max(...speeds);
    assert.ok(Math.abs(peak - 1.875 * D) <= 1e-12,
              `peak speed: expected 1.875 D / T = ${1.875 * D}, got ${peak}`);
    assert.equal(speeds.indexOf(peak), 50, 'the speed peaks at the middle row');
  });

  test('a spec file path gives the same CSV as stdin', () => {
    const file = path.join(tmp.dir, 'spec.json');
    fs.writeFileSync(file, JSON.stringify(MIN_JERK));
    const fromFile = bead(['trajectory', '--spec', file, '--rate', '100']);
    assert.equal(fromFile.status, 0, `exit status; stderr: ${fromFile.stderr}`);
    assert.equal(fromFile.stderr, '');
    const fromStdin = bead(['trajectory', '--spec', '-', '--rate', '100'], JSON.stringify(MIN_JERK));
    assert.equal(fromFile.stdout, fromStdin.stdout);
    // The default rate is 100 Hz.
    const byDefault = bead(['trajectory', '--spec', file]);
    assert.equal(byDefault.status, 0, byDefault.stderr);
    assert.equal(byDefault.stdout, fromFile.stdout);
    // Another rate, another grid: 1 s at 30 Hz is 31 rows.
    const at30 = bead(['trajectory', '--spec', file, '--rate', '30']);
    assert.equal(at30.status, 0, at30.stderr);
    assert.equal(parseTrajectoryCsv(at30.stdout).length, 31);
  });

  test('a spec that fails its checks exits 2, names time_map.b_per_s on stderr, prints nothing', () => {
    const r = bead(['trajectory', '--spec', '-', '--rate', '100'], JSON.stringify(BAD_B));
    assert.equal(r.status, 2, `exit status; stderr: ${r.stderr}`);
    assert.equal(r.stdout, '', 'stdout should be empty');
    assert.match(r.stderr, /time_map\.b_per_s/);
    assert.ok(r.stderr.includes('5 is outside [0, 2] for duration_s 2'), `stderr: ${r.stderr}`);

    const file = path.join(tmp.dir, 'bad.json');
    fs.writeFileSync(file, JSON.stringify(BAD_B));
    const fromFile = bead(['trajectory', '--spec', file]);
    assert.equal(fromFile.status, 2);
    assert.equal(fromFile.stdout, '');
    assert.match(fromFile.stderr, /time_map\.b_per_s/);

    const unknown = bead(['trajectory', '--spec', '-'], JSON.stringify({ ...MIN_JERK, height_m: 0.1 }));
    assert.equal(unknown.status, 2);
    assert.equal(unknown.stdout, '');
    assert.match(unknown.stderr, /height_m/);

    const badRate = bead(['trajectory', '--spec', '-', '--rate', '0'], JSON.stringify(MIN_JERK));
    assert.equal(badRate.status, 2);
    assert.equal(badRate.stdout, '');
    assert.match(badRate.stderr, /--rate/);
  });

  test('malformed JSON and a missing file exit 2 with a clear message', () => {
    const r = bead(['trajectory', '--spec', '-'], '{"kind": "min_jerk", "from": [0, 0');
    assert.equal(r.status, 2, `exit status; stderr: ${r.stderr}`);
    assert.equal(r.stdout, '');
    assert.match(r.stderr, /not valid JSON/);
    assert.match(r.stderr, /spec/);
    assert.match(r.stderr, /standard input/);

    const file = path.join(tmp.dir, 'broken.json');
    fs.writeFileSync(file, 'kind: min_jerk');
    const fromFile = bead(['trajectory', '--spec', file]);
    assert.equal(fromFile.status, 2);
    assert.equal(fromFile.stdout, '');
    assert.match(fromFile.stderr, /not valid JSON/);
    assert.ok(fromFile.stderr.includes(file), `stderr should name the file: ${fromFile.stderr}`);

    const missing = bead(['trajectory', '--spec', path.join(tmp.dir, 'nope.json')]);
    assert.equal(missing.status, 2);
    assert.equal(missing.stdout, '');
    assert.match(missing.stderr, /cannot read/);
  });
});

describe('POST /api/trajectories/preview', () => {
  let tmp;
  let server;

  const UP = Object.freeze({
    kind: 'up_and_over', from: [0.1, 0, 0.02], to: [-0.1, 0.1, 0.02], duration_s: 1, height_m: 0.05,
  });
  const preview = (body) => server.post('/api/trajectories/preview', body);

  before(async () => {
    tmp = makeTempDir('bead-it-traj-srv-');
    server = await startServer({ dbPath: path.join(tmp.dir, 'bead.db'), dir: tmp.dir });
  });

  after(async () => {
    if (server) {
      const exit = await server.stop();
      assert.equal(exit.killed, false, `expected bead serve to exit within 5 s of SIGTERM. Log:\n${server.logTail()}`);
    }
    tmp?.cleanup();
  });

  test('an up_and_over spec at 50 Hz → 200 with the summary and the samples', async () => {
    const p = expectJson(await preview({ spec: UP, rate_hz: 50 }), 200, 'preview up_and_over');
    assert.equal(p.duration_s, 1);
    assert.equal(typeof p.jerk_cost, 'number');
    assert.ok(p.jerk_cost > 0, `jerk_cost ${p.jerk_cost}`);
    const straight = dist(UP.from, UP.to);
    assert.ok(p.path_length_m > straight, `path_length_m ${p.path_length_m} should exceed ${straight}`);
    assert.equal(p.samples, 51);
    for (const key of ['t', 'position', 'velocity', 'acceleration', 'speed']) {
      assert.ok(Array.isArray(p[key]), `${key} should be an array`);
      assert.equal(p[key].length, 51, `${key}.length`);
    }
    p.t.forEach((t, i) => assert.equal(t, i / 50, `t[${i}]`));
    assert.deepEqual(p.position[0], UP.from);
    assert.deepEqual(p.position[50], UP.to);

    const z = p.position.map((q) => q[2]);
    const top = Math.max(...z);
    assert.equal(z.indexOf(top), 25, `max z should be at the middle sample, z = ${z}`);
    assert.ok(Math.abs(top - (UP.from[2] + UP.height_m)) <= 1e-12,
              `max z: expected from.z + height_m = ${UP.from[2] + UP.height_m}, got ${top}`);
    p.speed.forEach((s, i) => {
      assert.ok(Math.abs(s - Math.hypot(...p.velocity[i])) <= 1e-15, `speed[${i}] is |velocity|`);
    });

    // rate_hz defaults to 100.
    const byDefault = expectJson(await preview({ spec: UP }), 200, 'preview without rate_hz');
    assert.equal(byDefault.samples, 101);
    assert.equal(byDefault.jerk_cost, p.jerk_cost);
  });

  test('a min_jerk preview has jerk cost 720 D^2 / T^5 and path length D', async () => {
    const spec = { ...MIN_JERK, duration_s: 1.5 };
    const p = expectJson(await preview({ spec, rate_hz: 20 }), 200, 'preview min_jerk');
    const D = dist(FROM, TO);
    const cost = (720 * D * D) / 1.5 ** 5;
    assert.ok(Math.abs(p.jerk_cost - cost) <= 1e-9 * cost, `jerk_cost ${p.jerk_cost}, expected ${cost}`);
    assert.ok(Math.abs(p.path_length_m - D) <= 1e-10, `path_length_m ${p.path_length_m}, expected ${D}`);
    assert.equal(p.samples, 31);
    assert.deepEqual(p.position.at(-1), TO);
  });

  test('a spec that fails its checks → 422 naming spec.time_map.b_per_s', async () => {
    const err = expectError(await preview({ spec: BAD_B, rate_hz: 50 }), 422, 'invalid_field',
                            'spec.time_map.b_per_s', 'preview with b 5 on a 2 s movement');
    assert.equal(err.message,
                 'spec.time_map.b_per_s: 5 is outside [0, 2] for duration_s 2 (tau must be monotonic)');
    expectError(await preview({ spec: { ...UP, height_m: 'high' } }), 422, 'invalid_field',
                'spec.height_m', 'preview with a string height');
    expectError(await preview({ spec: { ...UP, from: [0, 0] } }), 422, 'invalid_field', 'spec.from',
                'preview with a two-element from');
    expectError(await preview({ spec: { ...UP, kind: 'spline' } }), 422, 'invalid_field', 'spec.kind',
                'preview with an unknown kind');
  });

  test('too many samples → 422 naming rate_hz', async () => {
    const spec = { ...MIN_JERK, duration_s: 10 };
    const err = expectError(await preview({ spec, rate_hz: 1e6 }), 422, 'invalid_field', 'rate_hz',
                            'preview of 10 s at 1 MHz');
    assert.match(err.message, /rate_hz/);
    expectError(await preview({ spec, rate_hz: 0 }), 422, 'invalid_field', 'rate_hz', 'rate_hz 0');
    expectError(await preview({ spec, rate_hz: -5 }), 422, 'invalid_field', 'rate_hz', 'rate_hz -5');
    expectError(await preview({ spec, rate_hz: '50' }), 422, 'invalid_field', 'rate_hz', 'rate_hz "50"');
  });

  test('unknown top-level fields, a missing spec and malformed JSON are refused', async () => {
    expectError(await preview({ spec: UP, rate_hz: 50, samples: 10 }), 422, 'unknown_field', 'samples',
                'preview with an unknown top-level field');
    expectError(await preview({ rate_hz: 50 }), 422, 'missing_field', 'spec', 'preview without spec');
    expectError(await preview({ spec: 'up_and_over' }), 422, 'invalid_field', 'spec',
                'preview with a string spec');
    expectError(await preview({ spec: { ...UP, start_s: 0 } }), 422, 'unknown_field', 'spec.start_s',
                'preview with start_s at the top of the spec');
    const raw = await server.request('POST', '/api/trajectories/preview', {
      body: '{"spec": {"kind": "min_jerk"', headers: { 'Content-Type': 'application/json' },
    });
    expectError(raw, 400, 'malformed_json', undefined, 'preview with truncated JSON');
    // The server is still fine.
    expectJson(await preview({ spec: UP, rate_hz: 10 }), 200, 'preview after the errors');
  });
});
