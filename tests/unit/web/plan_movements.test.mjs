// Unit tests of web/js/patient/plan_movements.js, run by node against the real server (BEAD_BIN):
// - the demo lays its plans out as the server does (POST /api/plans/preview, the layout every
//   live screen draws from), kind for kind, so that the demo shows what a session would run;
// - a live screen's movements are the server's, completed from their exercises only with what
//   the drawing needs (an up-and-over's height, a superposition's parts).
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';

import { startServer } from '../../integration/lib/server.mjs';
import { planMovements, movementsFor } from '../../../web/js/patient/plan_movements.js';
import { DEMO_SCENES, demoPlan } from '../../../web/js/patient/demo.js';

let server;

before(async () => {
  server = await startServer();
});

after(async () => {
  if (server) await server.stop();
});

async function serverLayout(plan) {
  const res = await server.post('/api/plans/preview', { plan, rate_hz: 10 });
  assert.equal(res.status, 200, `POST /api/plans/preview: ${res.status} ${res.text.slice(0, 300)}`);
  return res.json.movements;
}

const near = (a, b, what) => {
  assert.ok(Array.isArray(a) && Array.isArray(b), `${what}: ${JSON.stringify(a)} and ${JSON.stringify(b)}`);
  for (let i = 0; i < 3; i++) assert.ok(Math.abs(a[i] - b[i]) < 1e-3, `${what}: ${JSON.stringify(a)} vs the server's ${JSON.stringify(b)}`);
};

for (const scene of [...DEMO_SCENES, 'tour']) {
  test(`the demo's ${scene} is laid out as the server lays it out`, async () => {
    const plan = demoPlan(scene);
    const theirs = await serverLayout(plan);
    const mine = planMovements(plan);
    assert.equal(mine.length, theirs.length, `movements: ${mine.map((m) => m.kind).join(',')} vs ${theirs.map((m) => m.kind).join(',')}`);
    mine.forEach((m, i) => {
      const s = theirs[i];
      const what = `${scene} movement ${i} (${s.kind}${s.is_return ? ', a return' : ''})`;
      assert.equal(m.kind, s.kind, `${what}: kind`);
      assert.equal(m.exercise, s.exercise, `${what}: exercise`);
      assert.equal(m.is_return, s.is_return, `${what}: is_return`);
      assert.equal(m.mode, s.mode, `${what}: mode`);
      assert.equal(m.start_known, !s.starts_where_previous_ended, `${what}: where it starts is known`);
      assert.equal(m.rest_s, s.rest_s, `${what}: rest_s`);
      if (m.start_known) near(m.from, s.from, `${what}: from`);
      if (s.kind === 'fork') {
        assert.equal(m.targets.length, s.targets.length, `${what}: targets offered`);
        m.targets.forEach((t, k) => near(t, s.targets[k], `${what}: target ${k}`));
      } else {
        near(m.to, s.to, `${what}: to`);
      }
      if (s.kind === 'intercept' && !s.is_return) {
        assert.ok(Math.abs(m.intercept_s - s.intercept_s) < 0.011, `${what}: intercept_s ${m.intercept_s} vs ${s.intercept_s}`);
        assert.deepEqual(m.launch, s.launch, `${what}: launch`);
      }
    });
  });
}

test('a live screen takes the server\'s movements, with the height and the parts from the plan', async () => {
  const plan = demoPlan('tour');
  const theirs = await serverLayout(plan);
  const shown = movementsFor({ plan, movements: theirs.map(({ path, offered_paths, ball, ...m }) => m) });
  assert.equal(shown.length, theirs.length);
  const over = shown.find((m) => m.kind === 'up_and_over' && !m.is_return);
  assert.equal(over.height_m, plan.exercises[over.exercise].height_m);
  const sup = shown.find((m) => m.kind === 'superposition' && !m.is_return);
  assert.deepEqual(sup.parts, plan.exercises[sup.exercise].parts);
  assert.deepEqual(sup.first_target, plan.exercises[sup.exercise].target);
  const catchIt = shown.find((m) => m.kind === 'intercept' && !m.is_return);
  assert.ok(catchIt.launch && Number.isFinite(catchIt.intercept_s), 'the intercept keeps its launch and intercept_s');
  assert.equal(movementsFor({ plan, movements: [] }), null, 'without the server\'s movements, none');
});
