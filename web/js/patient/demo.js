// The demo (attract) mode of the patient's screen, /patient?demo=1: a small stand-in for the
// server that runs entirely in the page. It offers a scripted plan (every exercise kind, or one
// with &scene=point_to_point|up_and_over|superposition|fork|intercept) and sends the frames the
// server's WebSocket sends (hello, state, telemetry at 50 Hz with 4 samples each, trial), moving
// a synthetic hand that follows the bead, falls short on every third reach ("Try again"), and
// answers the person's input frames by pushing the hand (so the screen can be tried out without
// a robot). When the plan is done it starts again after a while.
import { ballAt, planMovements } from './plan_movements.js';

const SLOT_S = 0.02;     // one telemetry frame
const SAMPLES = 4;       // per frame (200 Hz)
const WAIT_S = 2.5;      // "created" before it starts
const SETTLE_S = 0.4;    // after a movement's path, until its verdict
const AGAIN_S = 8;       // after the end, until the demo starts over
const LAG_S = 0.25;      // the synthetic hand follows the bead this far behind
const RADIUS_M = 0.035;  // reached within this distance
const CATCH_M = 0.05;
const PUSH_DAMPING = 60; // N·s/m: a 15 N push moves the hand at 0.25 m/s
const PUSH_RETURN = 1.5; // 1/s: the pushed hand drifts back to its own path
const OFFSET_MAX = 0.12; // m

const COMMON = { mode: 'active_assisted', rest_s: 5, duration_s: 2 };
const EXERCISES = {
  point_to_point: { ...COMMON, kind: 'point_to_point', start: [0, 0, 0], targets: [[0.13, 0.1, 0], [0.15, -0.06, 0]] },
  up_and_over: { ...COMMON, kind: 'up_and_over', from: [-0.02, -0.08, 0], to: [0.12, 0.08, 0], height_m: 0.1, duration_s: 2.5, repetitions: 2 },
  superposition: { ...COMMON, kind: 'superposition', start: [0, 0, 0], target: [0.12, 0, 0], parts: [{ displacement: [0, 0, 0.1], start_s: 1, duration_s: 1 }], duration_s: 2.2, repetitions: 2 },
  fork: { ...COMMON, kind: 'fork', mode: 'active', start: [0, 0, 0], targets: [[0.12, 0.12, 0], [0.15, 0, 0], [0.12, -0.12, 0]], return_to_start: true, repetitions: 2 },
  intercept: {
    ...COMMON, kind: 'intercept', start: [0, 0, 0], return_to_start: true, repetitions: 2,
    launch: { position: [1.0, 0.3, 0.05], velocity: [-1.2267, -0.32, 3.639] },
  },
};
export const DEMO_SCENES = Object.keys(EXERCISES);

/** The demo's plan: one scene's exercise, or a tour of every kind once. */
export function demoPlan(scene) {
  if (EXERCISES[scene]) return { exercises: [EXERCISES[scene]] };
  return {
    exercises: [
      { ...EXERCISES.point_to_point },
      { ...EXERCISES.up_and_over, repetitions: 1 },
      { ...EXERCISES.superposition, repetitions: 1 },
      { ...EXERCISES.fork, repetitions: 1 },
      { ...EXERCISES.intercept, repetitions: 1 },
    ],
  };
}

const minJerk = (s) => {
  const u = Math.min(1, Math.max(0, s));
  return u * u * u * (10 - 15 * u + 6 * u * u);
};
const lerp3 = (a, b, f) => [a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1]), a[2] + f * (b[2] - a[2])];
const dist = (a, b) => Math.hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);

/** Where the bead is `t` s into movement m (choice: a fork's target). */
function beadAt(m, t, choice) {
  const d = m.duration_s;
  switch (m.kind) {
    case 'up_and_over': {
      const s = minJerk(t / d);
      const p = lerp3(m.from, m.to, s);
      p[2] += m.height_m * 64 * (s * (1 - s)) ** 3;
      return p;
    }
    case 'superposition': {
      const p = lerp3(m.from, m.first_target || m.to, minJerk(t / d));
      for (const part of m.parts || []) {
        const f = minJerk((t - part.start_s) / (part.duration_s ?? d));
        for (let i = 0; i < 3; i++) p[i] += f * part.displacement[i];
      }
      return p;
    }
    case 'fork': {
      const decide = 0.5; // the patient's choice, then the bead leads
      return lerp3(m.from, m.targets[choice] || m.targets[0], minJerk((t - decide) / d));
    }
    case 'intercept':
      return m.to ? lerp3(m.from, m.to, minJerk(t / (m.intercept_s || d))) : m.from;
    default:
      return lerp3(m.from, m.to, minJerk(t / d));
  }
}

/** The end of a movement's path, where the bead comes to rest. */
const pathEnd = (m, choice) => beadAt(m, 1e6, choice);

export class DemoServer {
  /** scene: a DEMO_SCENES name or '' (the tour); side: the affected side; onMessage(frame). */
  constructor({ scene = '', side = 'right', onMessage }) {
    this.plan = demoPlan(scene);
    this.movements = planMovements(this.plan);
    this.side = side === 'left' ? 'left' : 'right';
    this.onMessage = onMessage;
    this.force = [0, 0, 0];
    this.inputs = 0;
    this.sessionId = 0;
    this.timer = null;
    this.wall = null; // the wall clock (s) the slots have been run up to: not a session's, kept over a restart
    this.reset();
  }

  /** The session's movements as the server's hello gives them (copies: the demo moves its own). */
  layout() {
    return this.movements.map((m) => ({ ...m, starts_where_previous_ended: !m.start_known }));
  }

  /** What GET /api/sessions/{id}/display answers. */
  display() {
    return {
      session_id: this.sessionId, state: 'created', first_name: 'Alex', affected_side: this.side,
      plan: this.plan, trials_total: this.movements.length, websocket: null,
    };
  }

  reset() {
    this.sessionId++;
    this.t = 0;                   // session time
    this.state = 'created';
    this.phase = 'wait';          // wait | rest | move | end
    this.phaseT = 0;
    this.index = 0;
    this.reachNo = 0;
    this.hand = [...this.movements[0].from];
    this.offset = [0, 0, 0];      // the person's push
    this.bead = [...this.hand];
    this.caught = false;
    this.forkChoice = 0;
  }

  start() {
    this.onMessage({ type: 'hello', session: { id: this.sessionId, state: this.state, trials_total: this.movements.length, trials_completed: 0, plan: this.plan, movements: this.layout() } });
    this.timer = setInterval(() => this.pump(), SLOT_S * 1000);
  }

  get open() { return this.timer !== null; }

  send(obj) {
    if (obj?.type === 'input' && Array.isArray(obj.force_n)) {
      this.force = obj.force_n.map((v) => (Number.isFinite(v) ? v : 0));
      this.inputs++;
    }
    return true;
  }

  close() { clearInterval(this.timer); this.timer = null; }

  /** Runs the slots due by the wall clock (at most half a second of them: a hidden tab skips). */
  pump() {
    const now = performance.now() / 1000;
    if (this.wall === null || now - this.wall > 0.5) this.wall = now - SLOT_S;
    while (this.wall + SLOT_S <= now) {
      this.wall += SLOT_S;
      this.slot();
    }
  }

  slot() {
    const frame = { type: 'telemetry', t_s: [], hand: [], bead: [], speed_m_per_s: [], force_n: [], trial_index: [] };
    const dt = SLOT_S / SAMPLES;
    let closing = null;
    for (let i = 0; i < SAMPLES && !closing; i++) {
      const before = [...this.hand];
      closing = this.step(dt);
      frame.t_s.push(Number(this.t.toFixed(4)));
      frame.hand.push(this.hand.map((v) => Number(v.toFixed(5))));
      frame.bead.push(this.bead.map((v) => Number(v.toFixed(5))));
      frame.speed_m_per_s.push(Number((dist(before, this.hand) / dt).toFixed(4)));
      frame.force_n.push([...this.force]);
      frame.trial_index.push(this.phase === 'move' ? this.index : -1);
    }
    this.onMessage(frame);
    // A state or trial frame closes the slot early, as the server's do.
    if (closing) for (const m of closing) this.onMessage(m);
  }

  /** One 5 ms step; the frames it ends with (state, trial), or null. */
  step(dt) {
    this.t += dt;
    this.phaseT += dt;
    // The person's push moves the hand off its own path; it drifts back when they let go.
    for (let k = 0; k < 3; k++) {
      this.offset[k] += (this.force[k] / PUSH_DAMPING - PUSH_RETURN * this.offset[k]) * dt;
      this.offset[k] = Math.max(-OFFSET_MAX, Math.min(OFFSET_MAX, this.offset[k]));
    }
    const m = this.movements[this.index];
    switch (this.phase) {
      case 'wait':
        this.follow(m.from, dt);
        if (this.phaseT >= WAIT_S) return this.begin('rest', [{ type: 'state', state: 'running', t_s: this.t, active_s: 0 }], 'running');
        return null;
      case 'rest':
        this.bead = [...m.from];
        this.follow(m.from, dt);
        if (this.phaseT >= m.rest_s) {
          this.phase = 'move'; this.phaseT = 0; this.caught = false;
          if (!m.is_return) this.reachNo++;
          if (m.kind === 'fork') this.forkChoice = (this.reachNo - 1) % m.targets.length;
        }
        return null;
      case 'move':
        return this.moveStep(m, dt);
      case 'end':
        this.follow(this.bead, dt);
        if (this.phaseT >= AGAIN_S) {
          this.reset();
          this.onMessage({ type: 'hello', session: { id: this.sessionId, state: 'created', trials_total: this.movements.length, trials_completed: 0, plan: this.plan, movements: this.layout() } });
        }
        return null;
      default:
        return null;
    }
  }

  begin(phase, frames, state) {
    this.phase = phase;
    this.phaseT = 0;
    if (state) this.state = state;
    return frames;
  }

  /** The synthetic hand eases toward p (plus the person's push); a little wobble keeps it alive. */
  follow(p, dt) {
    const a = Math.min(1, dt / 0.08);
    const wobble = 0.0015 * Math.sin(this.t * 5.3);
    for (let k = 0; k < 3; k++) {
      const goal = p[k] + this.offset[k] + (k === 1 ? wobble : 0);
      this.hand[k] += a * (goal - this.hand[k]);
    }
  }

  moveStep(m, dt) {
    const t = this.phaseT;
    const weak = !m.is_return && this.reachNo % 3 === 2; // every third reach falls short
    this.bead = beadAt(m, t, this.forkChoice);
    const lag = m.kind === 'intercept' ? 0.1 : LAG_S; // a catch needs the hand on time
    let own = beadAt(m, Math.max(0, t - lag), this.forkChoice);
    if (weak) own = lerp3(m.from, own, m.kind === 'intercept' ? 0.2 : 0.55);
    this.follow(own, dt);

    if (m.kind === 'intercept') {
      const ball = ballAt(m.launch, t);
      if (t >= 0.3 && dist(ball, this.hand) <= CATCH_M) return this.verdict(m, 'caught');
      if (t >= m.duration_s) return this.verdict(m, 'missed');
      return null;
    }
    const end = m.kind === 'fork' ? 0.5 + m.duration_s : m.duration_s;
    if (t < end + SETTLE_S) return null;
    const target = pathEnd(m, this.forkChoice);
    return this.verdict(m, dist(this.hand, target) <= RADIUS_M ? 'reached' : 'timed_out', target);
  }

  verdict(m, outcome, target) {
    const trial = {
      index: m.index, exercise: m.exercise, kind: m.kind, mode: m.mode, is_return: m.is_return,
      outcome, target: target || m.to, selected_target: m.kind === 'fork' ? this.forkChoice : 0,
      start_s: Number((this.t - this.phaseT).toFixed(3)), end_s: Number(this.t.toFixed(3)), completed: true,
    };
    const frames = [{ type: 'trial', trial }];
    if (m.kind === 'fork' || m.kind === 'intercept') this.bead = [...this.hand]; // the bead stays where the hand ended
    this.index++;
    if (this.index >= this.movements.length) {
      this.index = this.movements.length - 1;
      frames.push({ type: 'state', state: 'completed', t_s: this.t, active_s: this.t });
      return this.begin('end', frames, 'completed');
    }
    // The next movement starts where this one ended (a fork's choice, a catch).
    const next = this.movements[this.index];
    if (!next.start_known || next.kind === 'point_to_point') next.from = [...this.bead];
    return this.begin('rest', frames);
  }
}
