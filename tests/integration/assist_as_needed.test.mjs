// Assist-as-needed through the real server (docs/api.md "Assist-as-needed"): 40-trial sessions
// (20 reaches, each with its way back) of simulated patients of increasing strength, whose
// exercise lowers its assistance by a step after 3 good reaches in a row and raises it after a
// failed one. The limp arm keeps full assistance; the ones that start their own reaches get
// less; every trial says what it ran with and why that changed, in the API and the trials CSV;
// the same seed gives the same sequence; and `bead simulate` reports the same as the server.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';

import { startServer, makeTempDir } from './lib/server.mjs';
import { createPatient, createSession, command, waitForState, expectJson, expectError, runBead } from './lib/bead.mjs';

const RULE = { kind: 'assist_as_needed', step: 0.1, min_assistance: 0.2, successes_to_lower: 3 };
const PLAN = {
  exercises: [{
    kind: 'point_to_point', mode: 'active_assisted', targets: [[0.12, 0, 0]], return_to_start: true,
    repetitions: 20, rest_s: 0.5, duration_s: 1.5, initiation_timeout_s: 3, adaptation: RULE,
  }],
};
const STRENGTHS = [0, 0.3, 1.0];

let server;
let patient;
const runs = new Map(); // strength → the reaches' [assistance, assistance_change]

before(async () => {
  server = await startServer();
  patient = await createPatient(server);
});
after(async () => server && server.stop());

async function run(strength, seed = 1) {
  const s = await createSession(server, patient.id, { plan: PLAN, patientModel: { strength, seed } });
  await command(server, s.id, 'start');
  await waitForState(server, s.id, 'completed', 120_000);
  const trials = expectJson(await server.get(`/api/sessions/${s.id}/trials`), 200, 'GET trials').trials;
  return { id: s.id, trials };
}

const sequence = (trials) => trials.filter((t) => !t.is_return).map((t) => [t.assistance, t.assistance_change]);
const show = (seq) => seq.map(([a, c]) => `${a.toFixed(1)}${c === 'lowered' ? '-' : c === 'raised' ? '+' : ''}`).join(' ');

test('the stored plan keeps its rule; a passive exercise or crossed bounds are refused', async () => {
  const s = await createSession(server, patient.id, { plan: PLAN });
  const stored = expectJson(await server.get(`/api/sessions/${s.id}`), 200, 'GET session').plan.exercises[0].adaptation;
  assert.deepEqual(stored, { ...RULE, max_assistance: 1, max_endpoint_error_m: 0.02, max_time_ratio: 1.5 },
    'the rule is stored with its defaults filled in');
  const passive = structuredClone(PLAN);
  passive.exercises[0].mode = 'passive';
  delete passive.exercises[0].initiation_timeout_s;
  expectError(await server.post('/api/sessions', { patient_id: patient.id, plan: passive }), 422,
    'unknown_field', 'plan.exercises[0].adaptation', 'adaptation of a passive exercise');
  const crossed = structuredClone(PLAN);
  crossed.exercises[0].adaptation = { ...RULE, min_assistance: 0.8, max_assistance: 0.5 };
  expectError(await server.post('/api/sessions', { patient_id: patient.id, plan: crossed }), 422,
    'invalid_field', 'plan.exercises[0].adaptation.max_assistance', 'min above max');
});

test('40-trial sessions: the limp arm keeps full assistance, the ones that start their reaches get less', async (t) => {
  for (const strength of STRENGTHS) {
    const { trials } = await run(strength);
    assert.equal(trials.length, 40, `strength ${strength}: 40 trials`);
    const seq = sequence(trials);
    runs.set(strength, seq);
    t.diagnostic(`strength ${strength}: ${show(seq)}`);
    // Every return runs with its reach's assistance.
    for (let i = 1; i < trials.length; i += 2) {
      assert.ok(trials[i].is_return, `trial ${i} is a return`);
      assert.equal(trials[i].assistance, trials[i - 1].assistance, `the return ${i} runs with its reach's assistance`);
      assert.equal(trials[i].assistance_change, 'none');
    }
  }
  const limp = runs.get(0);
  assert.ok(limp.every(([a, c]) => a === 1 && c === 'none'), `the limp arm keeps full assistance: ${show(limp)}`);
  for (const strength of STRENGTHS.slice(1)) {
    const seq = runs.get(strength);
    assert.equal(seq[0][0], 1, 'it starts at the exercise\u2019s assistance');
    assert.ok(seq.at(-1)[0] <= 0.5 + 1e-9, `strength ${strength} ends with less help: ${show(seq)}`);
    // Lowered by a step each time, after 3 reaches at the same value.
    for (let i = 1; i < seq.length; i++) {
      const [a, c] = seq[i];
      const [before] = seq[i - 1];
      if (c === 'lowered') assert.ok(Math.abs(before - a - RULE.step) < 1e-9, `reach ${i}: lowered by one step (${before} → ${a})`);
      else if (c === 'none') assert.equal(a, before, `reach ${i}: unchanged without a reason`);
    }
    assert.ok(seq.filter(([, c]) => c === 'lowered').length >= 3, `strength ${strength}: lowered at least 3 times`);
  }
});

test('the same seed gives the same sequence; bead simulate gives the server\u2019s', async () => {
  const again = sequence((await run(0.3)).trials);
  assert.deepEqual(again, runs.get(0.3), 'the same patient model and seed: the same assistance sequence');
  const tmp = makeTempDir('bead-it-aan-');
  try {
    const planFile = path.join(tmp.dir, 'plan.json');
    const patientFile = path.join(tmp.dir, 'patient.json');
    fs.writeFileSync(planFile, JSON.stringify(PLAN));
    fs.writeFileSync(patientFile, JSON.stringify({ strength: 0.3, seed: 1 }));
    const r = runBead(['simulate', '--plan', planFile, '--patient', patientFile]);
    assert.equal(r.status, 0, r.stderr);
    assert.deepEqual(sequence(JSON.parse(r.stdout).trials), runs.get(0.3), 'bead simulate: the same sequence');
  } finally {
    tmp.cleanup();
  }
});

test('the trials CSV has each trial\u2019s assistance and its change', async () => {
  const { id, trials } = await run(1.0);
  const res = await server.get(`/api/sessions/${id}/export?format=csv&table=trials`);
  assert.equal(res.status, 200);
  const [header, ...rows] = res.text.trim().split('\n').map((l) => l.split(','));
  const a = header.indexOf('assistance');
  const c = header.indexOf('assistance_change');
  assert.ok(a >= 0 && c >= 0, `columns assistance and assistance_change: ${header.join(',')}`);
  assert.deepEqual(rows.map((r) => [Number(r[a]), r[c]]), trials.map((t) => [t.assistance, t.assistance_change]));
});
