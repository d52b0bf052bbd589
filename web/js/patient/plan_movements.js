// A plan laid out as its movements (trials), in the order the server runs them
// (engine/therapy/movement_schedule.cpp): per repetition start → target₁ [→ start] → target₂ …,
// a move back to the start between repetitions, a straight passive move to an exercise's start
// when the previous one ended elsewhere (or after a fork or a catch, which only the session
// knows), then `start_at_trial` leaves the first trials out. The patient's screen needs no
// paths, only what each movement is: where from, where to, what to show (targets, the obstacle,
// the ball) and its rest before it. Positions are robot frame metres, [x, y, z].
import { WORKSPACE, inWorkspace } from '../workspace_views.js';

export const GRAVITY = [0, 0, -9.81];
const SAME_POINT_M = 1e-9;

const dist = (a, b) => Math.hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);
const add = (a, b) => [a[0] + b[0], a[1] + b[1], a[2] + b[2]];
const isPoint = (p) => Array.isArray(p) && p.length === 3 && p.every(Number.isFinite);

/** The ball of an intercept `t_s` after its launch ({position, velocity}). */
export function ballAt(launch, t) {
  const p = launch.position;
  const v = launch.velocity;
  return [0, 1, 2].map((i) => p[i] + v[i] * t + 0.5 * GRAVITY[i] * t * t);
}

// As the robot's plan searches (engine/therapy/intercept_plan): every ms from 0.3 s after the
// launch, 1 cm inside the workspace.
const INTERCEPT_STEP_S = 0.001;
const INTERCEPT_MIN_LEAD_S = 0.3;
const INTERCEPT_SPACE = { ...WORKSPACE, wall: 0.01 };

/**
 * Where an intercept's ball is best met: the point of its flight nearest `start` inside the
 * workspace, from 0.3 s after the launch to `window_s`, as the robot's plan chooses it.
 * {t_s, point}, or null when the ball never comes into reach.
 */
export function interceptPoint(start, launch, windowS) {
  if (!launch || !isPoint(launch.position) || !isPoint(launch.velocity)) return null;
  let best = null;
  const steps = Math.floor(windowS / INTERCEPT_STEP_S + 1e-9);
  for (let k = Math.ceil(INTERCEPT_MIN_LEAD_S / INTERCEPT_STEP_S - 1e-9); k <= steps; k++) {
    const t = k * INTERCEPT_STEP_S;
    const p = ballAt(launch, t);
    if (!inWorkspace(p, INTERCEPT_SPACE)) continue;
    const d = dist(p, start);
    if (!best || d < best.d) best = { t_s: t, point: p, d };
  }
  return best && { t_s: best.t_s, point: best.point };
}

/** A superposition's parts (its target switching given as the one part it stands for). */
function partsOf(e) {
  if (Array.isArray(e.parts)) return e.parts;
  if (isPoint(e.new_target) && isPoint(e.target) && Number.isFinite(e.switch_at_s)) {
    return [{ displacement: e.new_target.map((v, i) => v - e.target[i]), start_s: e.switch_at_s, duration_s: e.duration_s }];
  }
  return [];
}

/**
 * The plan's movements: [{index, exercise, kind, mode, is_return, from, to, targets, rest_s,
 * duration_s, height_m?, launch?, parts?, switching?, start_known}], or null for something that is
 * not a plan. `to` of an intercept is the point the ball is met (null if it cannot be).
 */
export function planMovements(plan) {
  const exercises = plan?.exercises;
  if (!Array.isArray(exercises) || !exercises.length) return null;
  const out = [];
  const startOf = (e) => (isPoint(e.start) ? e.start : isPoint(e.from) ? e.from : [0, 0, 0]);
  let position = startOf(exercises[0]);
  let known = true;
  const push = (m, end, endKnown) => {
    out.push({ index: out.length, start_known: known, ...m });
    position = end;
    known = endKnown;
  };
  const base = (e, exercise, isReturn) => ({
    exercise, kind: e.kind, mode: e.mode || 'passive', is_return: isReturn,
    rest_s: Number.isFinite(e.rest_s) ? e.rest_s : 0.5,
    duration_s: Number.isFinite(e.duration_s) ? e.duration_s : 2,
  });
  exercises.forEach((e, exercise) => {
    const start = startOf(e);
    const goBack = () => {
      const m = base(e, exercise, true);
      if (e.kind === 'up_and_over') m.height_m = e.height_m;
      else m.kind = 'point_to_point';
      push({ ...m, from: position, to: start, targets: [start] }, start, true);
    };
    if (!known || dist(position, start) > SAME_POINT_M) {
      // The robot brings the arm to this exercise's start: a straight passive move.
      push({ ...base(e, exercise, true), kind: 'point_to_point', mode: 'passive', from: position, to: start, targets: [start] }, start, true);
    }
    const meet = e.kind === 'intercept' ? interceptPoint(start, e.launch, base(e).duration_s) : null;
    const reps = Number.isInteger(e.repetitions) && e.repetitions > 0 ? e.repetitions : 1;
    for (let rep = 0; rep < reps && out.length <= 2000; rep++) {
      if (e.kind === 'fork') {
        const targets = (e.targets || []).filter(isPoint);
        push({ ...base(e, exercise, false), from: start, to: null, targets }, targets[0] || start, false);
        if (e.return_to_start) goBack();
      } else if (e.kind === 'intercept') {
        const to = meet ? meet.point : null;
        push({ ...base(e, exercise, false), from: start, to, targets: to ? [to] : [], launch: e.launch, intercept_s: meet?.t_s ?? null }, to || start, false);
        if (e.return_to_start) goBack();
      } else {
        const targets = e.kind === 'point_to_point' ? (e.targets || []) : [e.kind === 'up_and_over' ? e.to : e.target];
        for (const target of targets.filter(isPoint)) {
          const m = base(e, exercise, false);
          let to = target;
          if (e.kind === 'up_and_over') m.height_m = e.height_m;
          if (e.kind === 'superposition') {
            m.parts = partsOf(e);
            m.switching = !Array.isArray(e.parts);
            for (const p of m.parts) if (isPoint(p.displacement)) to = add(to, p.displacement);
          }
          push({ ...m, from: position, to, targets: [to], first_target: target }, to, true);
          if (e.return_to_start) goBack();
        }
      }
      if (!e.return_to_start && rep + 1 < reps) goBack();
    }
  });
  const skip = Number.isInteger(plan.start_at_trial) && plan.start_at_trial > 0 && plan.start_at_trial < out.length ? plan.start_at_trial : 0;
  return out.slice(skip).map((m, index) => ({ ...m, index, start_known: index === 0 ? true : m.start_known }));
}

/**
 * The movements a live screen shows: the server's (a session's `movements`, laid out by the
 * server as it runs them), with what the drawing needs from their exercises: an up-and-over's
 * height, a superposition's parts. Null without them: the screen then counts trials only. The
 * layout above (planMovements) is the demo's, which has no server.
 */
export function movementsFor({ plan, movements }) {
  if (!Array.isArray(movements) || !movements.length) return null;
  const exercises = plan?.exercises || [];
  return movements.map((m, i) => {
    const e = exercises[m.exercise] || {};
    const shown = {
      ...m, index: m.index ?? i, start_known: !m.starts_where_previous_ended,
      rest_s: Number.isFinite(m.rest_s) ? m.rest_s : 0.5,
      targets: Array.isArray(m.targets) && m.targets.length ? m.targets : m.to ? [m.to] : [],
    };
    if (m.kind === 'up_and_over') shown.height_m = e.height_m;
    if (m.kind === 'superposition' && !m.is_return) {
      shown.parts = partsOf(e);
      shown.switching = !Array.isArray(e.parts);
      shown.first_target = e.target;
    }
    return shown;
  });
}

/** The reach numbers: for each movement that is not a move back, its number from 1; and how many. */
export function reachNumbers(movements) {
  const numbers = [];
  let n = 0;
  for (const m of movements || []) numbers.push(m.is_return ? null : ++n);
  return { numbers, total: n };
}
