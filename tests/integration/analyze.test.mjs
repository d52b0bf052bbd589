// `bead analyze` through the real binary: a minimum-jerk reach sampled by `bead trajectory`
// (its CSV has t,x,y,z among other columns) analysed as one adequate sub-movement; bad CSVs are
// refused on stderr naming the line, exit status 2.
import { describe, test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';

import { makeTempDir, startServer } from './lib/server.mjs';
import { runBead, createPatient, createSession, command, waitForState, expectJson } from './lib/bead.mjs';

const SPEC = JSON.stringify({ kind: 'min_jerk', from: [0, 0, 0], to: [0.15, 0.05, 0], duration_s: 1.2 });

describe('bead analyze', () => {
  let tmp, reach;
  before(() => {
    tmp = makeTempDir('bead-it-analyze-');
    const sampled = runBead(['trajectory', '--spec', '-', '--rate', '1000'], SPEC);
    assert.equal(sampled.status, 0, `bead trajectory: ${sampled.stderr}`);
    reach = path.join(tmp.dir, 'reach.csv');
    fs.writeFileSync(reach, sampled.stdout);
  });
  after(() => tmp?.cleanup());

  test('a sampled minimum-jerk reach: one peak, PMV at the offset, adequate fit, path ratio 1', () => {
    const r = runBead(['analyze', '--input', reach]);
    assert.equal(r.status, 0, `bead analyze: exit ${r.status}: ${r.stderr}`);
    const m = JSON.parse(r.stdout);
    for (const k of ['onset_s', 'offset_s', 'movement_time_s', 'peak_speed_m_per_s', 'peak_speed_time_s',
      'mean_peak_speed_ratio', 'speed_peaks', 'pmv', 'path_length_ratio', 'min_jerk_fit', 'sparc', 'ldlj']) {
      assert.ok(k in m, `expected "${k}" in ${r.stdout.slice(0, 300)}`);
    }
    assert.equal(m.speed_peaks, 1);
    assert.equal(m.pmv.time_s, m.offset_s, 'PMV at the offset');
    assert.equal(m.min_jerk_fit.adequate, true);
    assert.ok(Math.abs(m.path_length_ratio - 1) < 1e-9, `path_length_ratio ${m.path_length_ratio}`);
    // Fligge eq 3: peak speed 1.875 D / T at mid-movement.
    const D = Math.hypot(0.15, 0.05);
    assert.ok(Math.abs(m.peak_speed_m_per_s - 1.875 * D / 1.2) < 1e-4, `peak ${m.peak_speed_m_per_s}`);
    assert.ok(Math.abs(m.peak_speed_time_s - 0.6) <= 0.001, `peak time ${m.peak_speed_time_s}`);
    assert.ok(m.sparc < -1.3 && m.sparc > -1.7, `SPARC of a minimum-jerk reach ≈ -1.4, got ${m.sparc}`);
    const csv = runBead(['analyze', '--input', reach, '--format', 'csv']);
    assert.equal(csv.status, 0, csv.stderr);
    const [header, row, extra] = csv.stdout.split('\n');
    assert.equal(extra, '', 'one header line and one row');
    const cells = Object.fromEntries(header.split(',').map((h, i) => [h, row.split(',')[i]]));
    assert.equal(Number(cells.speed_peaks), 1);
    assert.equal(cells.min_jerk_fit_adequate, 'true');
    assert.equal(Number(cells.pmv_time_s), m.pmv.time_s);
  });

  test('bad CSVs name the line and the problem, exit 2, nothing on stdout', () => {
    const cases = [
      ['t,x,y\n0,0,0\n', "line 1: the header has no column 'z'"],
      ['t,x,y,z\n0,0,0,0\n0.01,0,zz,0\n', "line 3: y is not a finite number: 'zz'"],
      ['t,x,y,z\n0,0,0,0\n0.01,0,0,0\n', 'a movement needs at least 5'],
      ['t,x,y,z\n0,0,0,0\n0.01,0,0,0\n0.02,0,0,0\n0.01,0,0,0\n', 'line 5: t = 0.01 s does not increase'],
      ['t,x,y,z\n0,0,0,0\n0.01,0,0,0\n0.02,0,0,0\n0.05,0,0,0\n', 'line 5: the sampling is not uniform'],
      ['t,x,y,z\n0,0,0,0\n0.01,0,0,0\n0.02,0,0,0\n0.03,0,0,0\n0.04,0,0,0\n0.05,0,0,0\n', 'no movement found'],
    ];
    for (const [text, expected] of cases) {
      const r = runBead(['analyze', '--input', '-'], text);
      assert.equal(r.status, 2, `${JSON.stringify(text)}: expected exit 2, got ${r.status} (${r.stderr})`);
      assert.ok(r.stderr.includes(expected), `${JSON.stringify(text)}: expected "${expected}" on stderr, got ${r.stderr}`);
      assert.equal(r.stdout, '');
    }
    const format = runBead(['analyze', '--input', reach, '--format', 'xml']);
    assert.equal(format.status, 2);
    assert.ok(format.stderr.includes('--format must be json or csv'), format.stderr);
  });
});

describe('bead reanalyze', () => {
  let tmp;
  before(() => { tmp = makeTempDir('bead-it-reanalyze-'); });
  after(() => tmp?.cleanup());

  test('recomputes stored trials from their telemetry, the same metrics again, only what is stale by default', async () => {
    const dbPath = path.join(tmp.dir, 'bead.db');
    let server = await startServer({ dbPath, dir: tmp.dir });
    let before;
    let id;
    try {
      const patient = await createPatient(server);
      const session = await createSession(server, patient.id);
      id = session.id;
      await command(server, id, 'start');
      await waitForState(server, id, 'completed', 30_000);
      before = expectJson(await server.get(`/api/sessions/${id}/trials`), 200, 'GET trials').trials;
    } finally {
      await server.stop();
    }
    assert.ok(before.every((t) => t.analysis_version === 2), 'analysed as they ended');
    const stale = runBead(['reanalyze', '--db', dbPath]);
    assert.equal(stale.status, 0, stale.stderr);
    assert.match(stale.stdout, /reanalysed 0 trial\(s\)/, 'nothing is stale');
    const all = runBead(['reanalyze', '--db', dbPath, '--all']);
    assert.equal(all.status, 0, all.stderr);
    assert.match(all.stdout, new RegExp(`reanalysed ${before.length} trial\\(s\\) of 1 session`), all.stdout);
    server = await startServer({ dbPath, dir: tmp.dir });
    try {
      const again = expectJson(await server.get(`/api/sessions/${id}/trials`), 200, 'GET trials again').trials;
      assert.deepEqual(again.map((t) => t.metrics), before.map((t) => t.metrics),
                       'the stored telemetry gives the metrics the live analysis gave');
    } finally {
      await server.stop();
    }
    const missing = runBead(['reanalyze', '--db', path.join(tmp.dir, 'none.db')]);
    assert.equal(missing.status, 2);
    assert.ok(missing.stderr.includes('cannot open'), missing.stderr);
  });

  test('lays the plans out for the device file the server runs with (--device)', async () => {
    const dir = path.join(tmp.dir, 'device');  // a first start of its own
    fs.mkdirSync(dir);
    const dbPath = path.join(dir, 'bead.db');
    const server = await startServer({ dbPath, dir });
    let id;
    try {
      const patient = await createPatient(server);
      // The patient initiates with 8 N, below the default device's cap (100 N).
      const plan = { exercises: [{ kind: 'point_to_point', mode: 'active_assisted', targets: [[0.1, 0, 0]], force_threshold_n: 8, initiation_timeout_s: 0.5 }] };
      id = (await createSession(server, patient.id, { plan })).id;
      await command(server, id, 'start');
      await waitForState(server, id, 'completed', 30_000);
    } finally {
      await server.stop();
    }
    const device = path.join(dir, 'device.json');
    fs.writeFileSync(device, JSON.stringify({ force_cap_n: 6, arm: { breakaway_force_n: 5 } }));
    const capped = runBead(['reanalyze', '--db', dbPath, '--all', '--device', device]);
    assert.equal(capped.status, 1, `a device whose cap is below the plan's threshold: ${capped.stdout} ${capped.stderr}`);
    assert.match(capped.stderr, new RegExp(`session ${id}: .*force_threshold_n.*the device's cap`), capped.stderr);
    fs.writeFileSync(device, JSON.stringify({ virtual_mass_kg: -2 }));
    const bad = runBead(['reanalyze', '--db', dbPath, '--device', device]);
    assert.equal(bad.status, 2);
    assert.ok(bad.stderr.includes('device.virtual_mass_kg'), bad.stderr);
    const fine = runBead(['reanalyze', '--db', dbPath, '--all']);
    assert.equal(fine.status, 0, fine.stderr);
    assert.match(fine.stdout, /of 1 session\(s\)/, fine.stdout);
  });
});
