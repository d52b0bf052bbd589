// Unit tests of web/js/plan_fields.js (the plan builder's fields by kind and mode), run by node
// on the schema the real server serves (GET /api/schema/plan from `bead serve`, BEAD_BIN).
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';

import { startServer } from '../../integration/lib/server.mjs';
import { PlanFields, screenRangeMessage } from '../../../web/js/plan_fields.js';

let server;
let schema;
let fields;

before(async () => {
  server = await startServer();
  const res = await server.get('/api/schema/plan');
  assert.equal(res.status, 200, `GET /api/schema/plan: ${res.status} ${res.text.slice(0, 200)}`);
  assert.match(res.headers['content-type'], /^application\/schema\+json/);
  schema = JSON.parse(res.text);
  fields = new PlanFields(schema);
});

after(async () => {
  if (server) await server.stop();
});

test('the schema is a draft 2020-12 JSON Schema of the plan', () => {
  assert.equal(schema.$schema, 'https://json-schema.org/draft/2020-12/schema');
  assert.deepEqual(schema.required, ['exercises']);
  assert.equal(schema.properties.force_cap_n.default, 100);
  assert.equal(schema.properties.exercises.maxItems, 20);
});

test('a fork cannot be passive; the other kinds take every mode', () => {
  assert.deepEqual(fields.kinds.map((k) => k.name), ['point_to_point', 'up_and_over', 'superposition', 'fork', 'intercept']);
  assert.deepEqual(fields.modesFor('fork'), ['active_assisted', 'active']);
  for (const kind of fields.kinds.map((k) => k.name).filter((k) => k !== 'fork')) {
    assert.deepEqual(fields.modesFor(kind), ['passive', 'active_assisted', 'active']);
  }
  assert.equal(fields.kindLabel('fork'), 'Fork (target choice)');
});

test('each kind and mode has its fields (docs/api.md "Plans")', () => {
  assert.deepEqual([...fields.allowedKeys('up_and_over', 'passive')].filter((k) => ['from', 'to', 'height_m', 'targets', 'start'].includes(k)), ['from', 'to', 'height_m']);
  assert.ok(fields.allowedKeys('point_to_point', 'active_assisted').has('initiation_timeout_s'));
  assert.ok(fields.allowedKeys('fork', 'active').has('force_threshold_n'), 'an active fork takes the initiation force');
  assert.ok(!fields.allowedKeys('point_to_point', 'active').has('force_threshold_n'));
  assert.ok(!fields.allowedKeys('intercept', 'active').has('movement_timeout_s'), 'an intercept lasts the ball\u2019s flight');
  assert.ok(fields.allowedKeys('intercept', 'passive').has('launch'));
  assert.equal(fields.fieldGroups('superposition', 'passive')[0].fields.map((f) => f.key).join(), 'start,target,parts,switch_at_s,new_target');
  assert.deepEqual(fields.fieldGroups('point_to_point', 'active').map((g) => g.title), ['Where', 'Timing', 'Active', 'Guidance']);
});

test('defaults, ranges, units and help come from the server', () => {
  const byKey = Object.fromEntries(fields.fields('point_to_point', 'active').map((f) => [f.key, f]));
  assert.deepEqual([byKey.duration_s.default, byKey.duration_s.min, byKey.duration_s.max, byKey.duration_s.unit], [2, 0.2, 30, 's']);
  assert.deepEqual([byKey.corridor_m.default, byKey.stall_s.default, byKey.movement_timeout_s.default], [0.02, 3, 120]);
  assert.deepEqual(byKey.start.default, [0, 0, 0]);
  assert.equal(byKey.targets.type, 'points');
  assert.deepEqual([byKey.targets.min, byKey.targets.max], [1, 50]);
  assert.deepEqual(fields.fields('fork', 'active').find((f) => f.key === 'targets').min, 2);
  for (const f of Object.values(byKey)) assert.ok(f.help.length > 10, `${f.key} has help: "${f.help}"`);
  assert.deepEqual(byKey.time_map.default, { kind: 'progress' });
  assert.deepEqual(fields.planFields().map((f) => [f.key, f.default]), [['force_cap_n', 100], ['start_at_trial', 0], ['arm', undefined]]);
  assert.deepEqual(fields.planFields().find((f) => f.key === 'arm').choices, ['left', 'right']);
  assert.deepEqual(fields.partFields().map((f) => f.key), ['displacement', 'start_s', 'duration_s']);
  assert.deepEqual(fields.launchFields().map((f) => [f.key, f.unit]), [['position', 'm'], ['velocity', 'm/s']]);
});

test('time maps by mode', () => {
  assert.deepEqual(fields.timeMapsFor('passive'), ['linear', 'quadratic']);
  assert.deepEqual(fields.timeMapsFor('active_assisted'), ['linear']);
  assert.deepEqual(fields.timeMapsFor('active'), ['progress']);
});

test('a new exercise has its required fields', () => {
  assert.deepEqual(fields.newExercise('point_to_point'), { kind: 'point_to_point', mode: 'passive', targets: [[0.12, 0, 0]] });
  const fork = fields.newExercise('fork');
  assert.equal(fork.mode, 'active_assisted');
  assert.equal(fork.targets.length, 2);
  assert.ok(fields.newExercise('intercept').launch.velocity);
  assert.equal(fields.newExercise('up_and_over').height_m, 0.06);
  assert.deepEqual(fields.newExercise('superposition').parts, [{ displacement: [0, 0, 0.08], start_s: 1 }]);
});

test('changing kind or mode keeps the shared fields and drops the others', () => {
  const p2p = { kind: 'point_to_point', mode: 'active', targets: [[0.1, 0, 0], [0, 0.1, 0]], duration_s: 1.5, corridor_m: 0.03, time_map: { kind: 'progress' } };
  const fork = fields.conform(p2p, 'fork', 'active');
  assert.deepEqual(fork.targets, p2p.targets, 'the targets carry over to a fork');
  assert.equal(fork.corridor_m, 0.03);
  assert.equal(fork.duration_s, 1.5);
  const passive = fields.conform(p2p, 'point_to_point', 'passive');
  assert.equal(passive.corridor_m, undefined, 'no corridor in passive');
  assert.equal(passive.time_map, undefined, 'progress is not a passive time map');
  const over = fields.conform(p2p, 'up_and_over', 'passive');
  assert.equal(over.targets, undefined);
  assert.deepEqual(over.to, [0.12, 0, 0]);
  const oneTarget = fields.conform({ kind: 'point_to_point', mode: 'active', targets: [[0.1, 0, 0]] }, 'fork', 'active');
  assert.equal(oneTarget.targets.length, 2, 'a fork gets two targets');
  const switching = fields.conform({ kind: 'superposition', target: [0.1, 0, 0], switch_at_s: 0.4, new_target: [0, 0.1, 0] }, 'superposition', 'active');
  assert.equal(switching.parts, undefined, 'a target switch is kept, not given parts');
});

test('every new exercise the fields make is accepted by the server as it is', async () => {
  for (const { name } of fields.kinds) {
    for (const mode of fields.modesFor(name)) {
      const plan = { exercises: [fields.newExercise(name, mode)] };
      const res = await server.post('/api/plans/preview', { plan, rate_hz: 5 });
      assert.equal(res.status, 200, `${name} ${mode}: ${JSON.stringify(plan)} → ${res.status} ${res.text.slice(0, 300)}`);
    }
  }
});

test('a server error names its field by path: fieldAt finds it in the schema', () => {
  const plan = { exercises: [
    { kind: 'up_and_over', mode: 'passive', to: [0.12, 0, 0], height_m: 0.06 },
    { kind: 'superposition', mode: 'active', target: [0.1, 0, 0], parts: [{ displacement: [0, 0, 0.05], start_s: 1 }] },
    { kind: 'intercept', mode: 'passive', launch: { position: [-1, 0, 0.1], velocity: [2, 0, 2.5] } },
  ] };
  const at = (path) => fields.fieldAt(plan, path);
  assert.deepEqual([at('plan.exercises[0].height_m').label, at('plan.exercises[0].height_m').unit], ['Lift height', 'm']);
  assert.equal(at('plan.exercises[1].corridor_m').key, 'corridor_m', 'by the exercise\u2019s own kind and mode');
  assert.equal(at('plan.exercises[0].corridor_m'), null, 'a passive exercise has no corridor');
  assert.equal(at('plan.exercises[1].parts[0].start_s').key, 'start_s');
  assert.equal(at('plan.exercises[2].launch.velocity').unit, 'm/s');
  assert.equal(at('plan.force_cap_n').key, 'force_cap_n');
  assert.equal(at('plan.exercises[7].height_m'), null, 'no such exercise');
  assert.equal(at('patient_model.strength'), null);
});

test('range messages about a field in metres are said in cm with its label, from the schema', async () => {
  const plan = { exercises: [{ kind: 'up_and_over', mode: 'active', to: [0.12, 0, 0], height_m: 0.5, corridor_m: 0.02 }] };
  const res = await server.post('/api/plans/preview', { plan });
  assert.equal(res.status, 422, res.text);
  const { error } = JSON.parse(res.text);
  assert.equal(error.field, 'plan.exercises[0].height_m');
  assert.match(error.message, /height_m must be between 0\.01 and 0\.3/, 'the API keeps its SI message');
  assert.equal(screenRangeMessage(fields.fieldAt(plan, error.field), error.message), 'Lift height must be between 1 and 30 cm (it is 50 cm)');
  // a corridor of 0: the server's "greater than 0 m" is its range in cm too
  plan.exercises[0].height_m = 0.06;
  plan.exercises[0].corridor_m = 0;
  const zero = JSON.parse((await server.post('/api/plans/preview', { plan })).text).error;
  assert.equal(zero.field, 'plan.exercises[0].corridor_m');
  assert.equal(screenRangeMessage(fields.fieldAt(plan, zero.field), zero.message), 'Corridor must be between 0.1 and 20 cm (it is 0 cm)');
  // fields in other units, and other messages, as the server says them
  const duration = fields.fieldAt(plan, 'plan.exercises[0].duration_s');
  assert.equal(screenRangeMessage(duration, 'plan.exercises[0].duration_s must be between 0.2 and 30 (got 40)'),
    'plan.exercises[0].duration_s must be between 0.2 and 30 (got 40)');
  const height = fields.fieldAt(plan, 'plan.exercises[0].height_m');
  assert.equal(screenRangeMessage(height, 'plan.exercises[0].height_m must be a number'), 'plan.exercises[0].height_m must be a number');
  assert.equal(screenRangeMessage(null, 'anything'), 'anything');
});
