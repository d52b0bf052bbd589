// Unit tests of web/js/plan_schema.js (the plan builder's fields by kind and mode), run by node.
import { test } from 'node:test';
import assert from 'node:assert/strict';

import { KINDS, MODES, modesFor, fieldGroups, allowedKeys, timeMapsFor, newExercise, conform } from '../../../web/js/plan_schema.js';

test('a fork cannot be passive; the other kinds take every mode', () => {
  assert.deepEqual(modesFor('fork'), ['active_assisted', 'active']);
  for (const kind of Object.keys(KINDS).filter((k) => k !== 'fork')) assert.deepEqual(modesFor(kind), Object.keys(MODES));
});

test('each kind and mode has its fields (docs/api.md "Plans")', () => {
  assert.deepEqual([...allowedKeys('up_and_over', 'passive')].filter((k) => ['from', 'to', 'height_m', 'targets', 'start'].includes(k)), ['from', 'to', 'height_m']);
  assert.ok(allowedKeys('point_to_point', 'active_assisted').has('initiation_timeout_s'));
  assert.ok(allowedKeys('fork', 'active').has('force_threshold_n'), 'an active fork takes the initiation force');
  assert.ok(!allowedKeys('point_to_point', 'active').has('force_threshold_n'));
  assert.ok(!allowedKeys('intercept', 'active').has('movement_timeout_s'), 'an intercept lasts the ball\u2019s flight');
  assert.ok(allowedKeys('intercept', 'passive').has('launch'));
  assert.equal(fieldGroups('superposition', 'passive')[0].fields.map((f) => f.key).join(), 'start,target,parts');
});

test('time maps by mode', () => {
  assert.deepEqual(timeMapsFor('passive'), ['linear', 'quadratic']);
  assert.deepEqual(timeMapsFor('active_assisted'), ['linear']);
  assert.deepEqual(timeMapsFor('active'), ['progress']);
});

test('a new exercise has its required fields', () => {
  assert.deepEqual(newExercise('point_to_point'), { kind: 'point_to_point', mode: 'passive', targets: [[0.12, 0, 0]] });
  const fork = newExercise('fork');
  assert.equal(fork.mode, 'active_assisted');
  assert.equal(fork.targets.length, 2);
  assert.ok(newExercise('intercept').launch.velocity);
  assert.equal(newExercise('up_and_over').height_m, 0.06);
});

test('changing kind or mode keeps the shared fields and drops the others', () => {
  const p2p = { kind: 'point_to_point', mode: 'active', targets: [[0.1, 0, 0], [0, 0.1, 0]], duration_s: 1.5, corridor_m: 0.03, time_map: { kind: 'progress' } };
  const fork = conform(p2p, 'fork', 'active');
  assert.deepEqual(fork.targets, p2p.targets, 'the targets carry over to a fork');
  assert.equal(fork.corridor_m, 0.03);
  assert.equal(fork.duration_s, 1.5);
  const passive = conform(p2p, 'point_to_point', 'passive');
  assert.equal(passive.corridor_m, undefined, 'no corridor in passive');
  assert.equal(passive.time_map, undefined, 'progress is not a passive time map');
  const over = conform(p2p, 'up_and_over', 'passive');
  assert.equal(over.targets, undefined);
  assert.deepEqual(over.to, [0.12, 0, 0]);
  const oneTarget = conform({ kind: 'point_to_point', mode: 'active', targets: [[0.1, 0, 0]] }, 'fork', 'active');
  assert.equal(oneTarget.targets.length, 2, 'a fork gets two targets');
});
