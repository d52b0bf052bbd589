// What the analysis says of a catch (docs/api.md "Sessions" metrics, "Command line: bead
// simulate"): a movement of one sub-movement has no distinct PMV; the simulated catcher's
// predictive and corrective sub-movements give a distinct one before the interception point,
// whose time and distance from the PMV each caught trial carries; `bead simulate --telemetry`
// writes every sample as the server's telemetry CSV, the same rows for the same plan and seed.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';

import { startServer, makeTempDir } from './lib/server.mjs';
import { createPatient, createSession, command, waitForState, expectJson, getCsv, runBead } from './lib/bead.mjs';

const CATCH = {
  exercises: [{
    kind: 'intercept', mode: 'active', start: [0, 0, 0],
    // A long throw, passing 20 cm to the side: the catcher's predictive sub-movement has ended
    // before the ball comes, and a corrective one meets it.
    launch: { position: [-3, 0.2, 0.1], velocity: [3.6, -0.1, 4] }, duration_s: 2, repetitions: 4, rest_s: 0.5,
  }],
};
const REACH = { exercises: [{ kind: 'point_to_point', targets: [[0.12, 0.04, 0]], return_to_start: true }] };
const CATCHER = { strength: 1, seed: 11 };

let server;
let patient;

before(async () => {
  server = await startServer();
  patient = await createPatient(server);
});
after(async () => server && server.stop());

async function run(plan, patientModel) {
  const s = await createSession(server, patient.id, { plan, patientModel });
  await command(server, s.id, 'start');
  await waitForState(server, s.id, 'completed', 60_000);
  return { id: s.id, trials: expectJson(await server.get(`/api/sessions/${s.id}/trials`), 200, 'GET trials').trials };
}

test('a rest-to-rest reach has no distinct PMV and no interception', async () => {
  const { trials } = await run(REACH, { strength: 0, seed: 1 });
  for (const t of trials) {
    assert.equal(t.analysis_version, 2);
    assert.equal(t.metrics.pmv.distinct, false, `trial ${t.index}: one sub-movement`);
    assert.equal(t.metrics.pmv.time_s, t.metrics.offset_s, 'the point is the movement\u2019s end');
    assert.equal(t.metrics.interception, null);
  }
});

test('each caught ball has its interception point, after a distinct PMV', async (t) => {
  const { trials } = await run(CATCH, CATCHER);
  const caught = trials.filter((x) => x.outcome === 'caught');
  assert.ok(caught.length >= 3, `the catcher catches: ${trials.map((x) => x.outcome).join(', ')}`);
  for (const x of caught) {
    const ip = x.metrics.interception;
    assert.ok(ip, `trial ${x.index}: an interception`);
    assert.ok(Math.abs(ip.time_s - x.end_s) < 0.002, `the catch ends the trial: ${ip.time_s} vs ${x.end_s}`);
    if (!x.metrics.pmv.distinct) {
      assert.deepEqual([ip.pmv_to_ip_s, ip.pmv_to_ip_m], [null, null], 'no PMV to measure from');
      continue;
    }
    assert.ok(ip.pmv_to_ip_s > 0 && ip.pmv_to_ip_s < 1, `PMV before the IP: ${ip.pmv_to_ip_s} s`);
    assert.ok(ip.pmv_to_ip_m > 0.001 && ip.pmv_to_ip_m < 0.3, `PMV to IP ${ip.pmv_to_ip_m} m`);
    t.diagnostic(`trial ${x.index}: PMV→IP ${ip.pmv_to_ip_s.toFixed(3)} s, ${(ip.pmv_to_ip_m * 1000).toFixed(0)} mm`);
  }
  const distinct = caught.filter((x) => x.metrics.pmv.distinct).length;
  assert.ok(distinct >= 2, `predictive then corrective sub-movements: a distinct PMV in ${distinct} of ${caught.length}`);
  for (const x of trials.filter((y) => y.outcome !== 'caught')) assert.equal(x.metrics.interception, null);
});

test('bead simulate --telemetry writes the server\u2019s telemetry CSV, sample for sample', async () => {
  const { id } = await run(CATCH, CATCHER);
  const served = (await getCsv(server, id)).text;
  const tmp = makeTempDir();
  try {
    const planFile = path.join(tmp.dir, 'plan.json');
    const patientFile = path.join(tmp.dir, 'patient.json');
    const csvFile = path.join(tmp.dir, 'telemetry.csv');
    fs.writeFileSync(planFile, JSON.stringify(CATCH));
    fs.writeFileSync(patientFile, JSON.stringify(CATCHER));
    const r = runBead(['simulate', '--plan', planFile, '--patient', patientFile, '--telemetry', csvFile]);
    assert.equal(r.status, 0, r.stderr);
    const result = JSON.parse(r.stdout);
    const written = fs.readFileSync(csvFile, 'utf8');
    const lines = written.trim().split('\n');
    assert.equal(lines.length - 1, result.samples, 'one row per sample');
    assert.equal(lines[0], served.trim().split('\n')[0], 'the same columns');
    assert.equal(written, served, 'the same rows as the server recorded for the same plan and seed');
    const refused = runBead(['simulate', '--plan', planFile, '--telemetry', path.join(tmp.dir, 'no-dir', 'x.csv')]);
    assert.equal(refused.status, 2);
    assert.match(refused.stderr, /cannot write the telemetry to/);
  } finally {
    tmp.cleanup();
  }
});
