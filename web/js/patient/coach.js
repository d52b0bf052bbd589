// What the patient's screen shows, from the session's frames (the same the therapist's socket
// sends: hello, telemetry, state, trial, event; docs/api.md "WebSocket") and its plan's
// movements: the message over the room (countdown, Go, Well done / Try again, rest, pause,
// end), the line saying what to do, the progress, and what the room draws (targets, obstacle,
// ball). No DOM here: main.js puts it on the page and room.js draws it.
import { TERMINAL_STATES } from '../dom.js';
import { ballAt, movementsFor, reachNumbers } from './plan_movements.js';
import { Timeline } from './timeline.js';

export const FEEDBACK_S = 1.8; // "Well done!" / "Try again" stay this long after a trial ends
export const GO_S = 0.8;       // "Go!" at a movement's start
export const COUNTDOWN_S = 3;  // 3-2-1 over the last seconds of a rest
const SUCCESS = new Set(['reached', 'caught']);
const RETRY = new Set(['timed_out', 'missed']);

const INSTRUCTIONS = {
  point_to_point: 'Move your hand to the green target',
  up_and_over: 'Lift your hand over the block to the target',
  superposition: 'Reach for the target — watch, it may move',
  fork: 'Choose a target and move to it',
  intercept: 'Catch the ball!',
  return: 'Back to the start',
  follow: 'Relax and follow the yellow light',
};
const NEXT = {
  point_to_point: 'Next: a reach to the green target',
  up_and_over: 'Next: over the block',
  superposition: 'Next: reach for the target',
  fork: 'Next: choose a target',
  intercept: 'Next: catch the ball',
  return: 'Next: back to the start',
};
/** What to do in a movement: the robot leads a passive one, the patient the others. */
function instructionFor(m) {
  if (!m) return INSTRUCTIONS.follow;
  if (m.is_return) return m.mode === 'passive' ? INSTRUCTIONS.follow : INSTRUCTIONS.return;
  if (m.mode === 'passive' && m.kind !== 'intercept') return INSTRUCTIONS.follow;
  return INSTRUCTIONS[m.kind] || INSTRUCTIONS.point_to_point;
}
const PRAISE = ['Well done!', 'Great reach!', 'Well done!', 'Excellent!'];

export class Coach {
  constructor() {
    this.timeline = new Timeline();
    this.firstName = '';
    this.side = 'unknown';
    this.plan = null;
    this.movements = null;
    this.reach = { numbers: [], total: 0 };
    this.trialsTotal = null;
    this.state = null;
    this.sessionId = null;
    this.frames = 0;
    this.resetSession();
  }

  /** Forgets what happened in the session (a new one starts: the demo's next loop). */
  resetSession() {
    this.timeline.clear();
    this.trialsEnded = new Map(); // index → outcome, of the trials whose frame came
    this.lastBegun = -1;          // the highest trial index seen in the telemetry
    this.curTrial = -1;           // of the newest sample, and its phase time
    this.curPhase = 0;
    this.lastT = null;
    this.feedback = null;         // {kind: 'success' | 'retry', at (wall s), index, text}
    this.encourageAt = -Infinity; // a stall: "Keep going" for a while
    this.reached = 0;
    this.reachesDone = 0;
  }

  get mirrored() { return this.side === 'left'; }

  /** The display's facts: GET /api/sessions/{id}/display (or the demo's). */
  setDisplay(d) {
    if (!d) return;
    if (d.session_id !== undefined) this.sessionId = d.session_id;
    if (typeof d.first_name === 'string') this.firstName = d.first_name.trim();
    if (typeof d.affected_side === 'string') this.side = d.affected_side;
    if (Number.isInteger(d.trials_total)) this.trialsTotal = d.trials_total;
    if (d.plan || d.movements) this.setPlan(d.plan ?? this.plan, d.movements);
    if (d.state) this.state = d.state;
  }

  /** The plan, and the server's layout of it when given (kept until another comes). */
  setPlan(plan, movements) {
    this.plan = plan || null;
    if (!Array.isArray(movements) || !movements.length) return;
    this.movements = movementsFor({ plan, movements });
    this.reach = reachNumbers(this.movements);
  }

  /** A server frame. `now`: wall clock, s. */
  onMessage(m, now) {
    switch (m?.type) {
      case 'hello': {
        const s = m.session || {};
        if (s.id !== undefined && this.sessionId !== null && s.id !== this.sessionId) this.resetSession();
        if (s.id !== undefined) this.sessionId = s.id;
        if (s.state) this.state = s.state;
        if (Number.isInteger(s.trials_total)) this.trialsTotal = s.trials_total;
        if ((s.plan && !this.plan) || (Array.isArray(s.movements) && s.movements.length)) this.setPlan(s.plan ?? this.plan, s.movements);
        if (Number.isInteger(s.trials_completed) && s.trials_completed > 0) this.lastBegun = Math.max(this.lastBegun, s.trials_completed - 1);
        break;
      }
      case 'telemetry': this.onTelemetry(m, now); break;
      case 'state': if (m.state) this.state = m.state; break;
      case 'trial': this.onTrial(m.trial, now); break;
      case 'event':
        if (m.event?.kind === 'stall') this.encourageAt = now;
        break;
      default: break;
    }
  }

  onTelemetry(m, now) {
    const ts = m.t_s || [];
    if (!ts.length) return;
    this.frames++;
    for (let i = 0; i < ts.length; i++) {
      const t = ts[i];
      if (this.lastT !== null && t <= this.lastT && t > this.lastT - 1) continue; // seen already
      const trial = Number.isInteger(m.trial_index?.[i]) ? m.trial_index[i] : this.curTrial;
      if (trial !== this.curTrial || this.lastT === null || t < this.lastT) {
        this.curTrial = trial;
        this.curPhase = 0;
      } else if (this.state === 'running') {
        this.curPhase += t - this.lastT; // the rest's and the trial's clocks stand still in a pause
      }
      this.lastT = t;
      if (trial > this.lastBegun) this.lastBegun = trial;
      this.timeline.push(t, m.hand?.[i], m.bead?.[i], trial, this.curPhase, this.lastBegun);
    }
    this.timeline.arrived(ts[ts.length - 1], now);
  }

  onTrial(trial, now) {
    if (!trial || !Number.isInteger(trial.index)) return;
    if (this.trialsEnded.has(trial.index)) return;
    this.trialsEnded.set(trial.index, trial.outcome);
    if (trial.index > this.lastBegun) this.lastBegun = trial.index;
    const mv = this.movements?.[trial.index];
    if (trial.is_return ?? mv?.is_return) return; // a move back to the start: no verdict
    let kind = null;
    if (SUCCESS.has(trial.outcome)) kind = 'success';
    else if (RETRY.has(trial.outcome)) kind = 'retry';
    if (!kind) return;
    this.reachesDone++;
    if (kind === 'success') this.reached++;
    const text = kind === 'success' ? PRAISE[this.reached % PRAISE.length] : 'Try again';
    this.feedback = { kind, at: now, index: trial.index, text };
  }

  /** What to show at wall time `now` (s). */
  view(now) {
    const tl = this.timeline;
    const s = tl.at(tl.drawTime(now));
    const state = this.state;
    const trial = s.has ? s.trial : -1;
    const running = state === 'running' || state === 'paused';
    const mv = this.movements;
    const nextIndex = s.has ? s.last + 1 : this.lastBegun + 1;
    const current = running && trial >= 0 ? mv?.[trial] ?? null : null;
    const upcoming = running && trial < 0 ? mv?.[nextIndex] ?? null : null;
    const shown = current || upcoming;
    const index = trial >= 0 ? trial : nextIndex;

    const v = {
      sample: s, state, trial, index, movement: shown, moving: !!current,
      overlay: 'none', big: '', small: '', instruction: '', progress: this.progress(index),
      ball: null, ballTrail: null, targets: [], obstacle: null, home: null,
    };

    // The room: what this movement (or the next) needs.
    if (shown) {
      const phase = current ? s.phase : 0;
      v.targets = this.targetsOf(shown, phase);
      if (shown.kind === 'up_and_over' && Number.isFinite(shown.height_m)) {
        v.obstacle = { from: shown.from, to: shown.to, height_m: shown.height_m };
      }
      if (!shown.is_return && Array.isArray(shown.from)) v.home = shown.from;
      if (current && shown.launch && !this.trialsEnded.has(trial) && phase <= shown.duration_s) {
        v.ball = ballAt(shown.launch, phase);
        v.ballTrail = [];
        for (let k = 1; k <= 6 && phase - 0.035 * k >= 0; k++) v.ballTrail.push(ballAt(shown.launch, phase - 0.035 * k));
      }
    }

    // The message over the room and the line under it.
    const fb = this.feedback && now - this.feedback.at < FEEDBACK_S ? this.feedback : null;
    const name = this.firstName;
    const terminal = TERMINAL_STATES.has(state);
    if (!state) {
      v.overlay = 'connecting'; v.big = 'Connecting…'; v.small = 'The exercises will appear here';
    } else if (state === 'paused') {
      v.overlay = 'paused'; v.big = 'Paused'; v.small = 'Relax — your therapist will continue soon';
    } else if (fb && !(current && current.index > fb.index)) {
      // The last reach's verdict shows before the end, too.
      v.overlay = fb.kind; v.big = fb.text;
      v.small = fb.kind === 'success' ? '' : 'Nearly there — you can do it';
      if (terminal) { v.ball = null; v.targets = []; v.obstacle = null; v.home = null; }
    } else if (terminal) {
      v.overlay = 'end';
      v.big = name ? `All done, ${name}!` : 'All done!';
      v.small = state === 'completed' && this.reachesDone
        ? `You reached ${this.reached} of ${this.reachesDone} targets. Thank you!`
        : 'The session has ended. Thank you!';
      v.targets = []; v.ball = null; v.obstacle = null; v.home = null;
    } else if (state === 'created') {
      v.overlay = 'waiting'; v.big = name ? `Hello, ${name}!` : 'Hello!'; v.small = 'Your exercises will start soon';
    } else if (running && trial >= 0) {
      // A movement under way (known or not: without the plan's movements it is just a movement).
      // "Go!" (not over a ball in flight: the throw is the start).
      if (s.phase < GO_S && current?.kind !== 'intercept') { v.overlay = 'go'; v.big = 'Go!'; }
      v.instruction = instructionFor(current);
      if (now - this.encourageAt < 4) v.instruction = 'Keep going — you can do it!';
    } else if (state === 'running') {
      const rest = upcoming?.rest_s ?? 0.5;
      const left = rest - (s.has ? s.phase : 0);
      if (left <= COUNTDOWN_S) {
        v.overlay = 'countdown'; v.big = String(Math.max(1, Math.ceil(left)));
        v.small = upcoming?.is_return ? 'Get ready to move back' : 'Get ready';
      } else {
        v.overlay = 'rest'; v.big = 'Rest'; v.small = 'Relax your arm';
        v.restLeft = left;
      }
      v.countdownLeft = Math.max(0, left);
      if (upcoming) v.instruction = upcoming.is_return ? NEXT.return : NEXT[upcoming.kind] || NEXT.point_to_point;
    }
    return v;
  }

  /** The targets of a movement `phase` s into it: [{p, kind: 'target' | 'home'}]. */
  targetsOf(m, phase) {
    if (m.is_return) return m.to ? [{ p: m.to, kind: 'home' }] : [];
    if (m.kind === 'intercept') return m.to ? [{ p: m.to, kind: 'catch' }] : [];
    if (m.kind === 'superposition' && Array.isArray(m.parts) && Array.isArray(m.first_target)) {
      // The target moves as each part starts (a switch, or a lift to the shelf).
      const p = [...m.first_target];
      for (const part of m.parts) {
        if (phase >= (part.start_s ?? 0) && Array.isArray(part.displacement)) for (let i = 0; i < 3; i++) p[i] += part.displacement[i];
      }
      return [{ p, kind: 'target' }];
    }
    return (m.targets || []).map((p) => ({ p, kind: 'target' }));
  }

  /** "Reach 3 of 12" (returns not counted); without the movements, the trials. */
  progress(index) {
    const st = this.state;
    if (this.movements && this.reach.total) {
      const total = this.reach.total;
      let n = null;
      for (let i = Math.max(0, index); i < this.movements.length && n === null; i++) n = this.reach.numbers[i];
      if (n === null) n = total;
      if (TERMINAL_STATES.has(st)) return { label: 'Finished', done: 1, n: total, total };
      return { label: `Reach ${n} of ${total}`, done: (n - 1) / total, n, total };
    }
    const total = this.trialsTotal;
    if (!total) return { label: '', done: 0, n: 0, total: 0 };
    const n = Math.min(total, Math.max(1, index + 1));
    return { label: `Movement ${n} of ${total}`, done: (n - 1) / total, n, total };
  }
}
