// The telemetry as a timeline the screen draws from at 60 fps: samples arrive at 200 Hz in
// frames at 50 Hz (a burst every 20 ms, and late or in clumps over a network), so each animation
// frame is drawn at a session time a little behind the newest sample and interpolated between
// the two samples around it. Fixed-size ring buffers: nothing grows with the session's length.
const CAPACITY = 512;     // samples kept: 2.5 s at 200 Hz
export const DELAY_S = 0.06; // drawn this far behind the newest telemetry (3 frames' slots)

export class Timeline {
  constructor(capacity = CAPACITY) {
    this.cap = capacity;
    this.t = new Float64Array(capacity);
    this.hand = new Float32Array(capacity * 3);
    this.bead = new Float32Array(capacity * 3);
    this.trial = new Int32Array(capacity);
    this.phase = new Float64Array(capacity); // time in the rest or trial so far, pauses left out
    this.last = new Int32Array(capacity);    // the highest trial index begun up to the sample
    this.count = 0;
    this.head = 0; // next write
    this.offset = null; // wall clock (s) minus session time, as the frames arrive
    this.offsetAt = 0;
    this.out = { t: 0, hand: [0, 0, 0], bead: [0, 0, 0], trial: -1, phase: 0, last: -1, has: false };
  }

  get newest() { return this.count ? this.t[(this.head - 1 + this.cap) % this.cap] : null; }
  get oldest() { return this.count ? this.t[(this.head - this.count + this.cap) % this.cap] : null; }

  clear() { this.count = 0; this.head = 0; this.offset = null; this.out.has = false; }

  /**
   * One sample; `hand`, `bead`: [x, y, z] (either may be missing: the last one is kept); `trial`
   * the telemetry's trial_index, `phase` the time in it, `last` the highest trial begun so far.
   */
  push(t, hand, bead, trial, phase, last) {
    const newest = this.newest;
    if (newest !== null && t <= newest) {
      if (t < newest - 1) this.clear(); // a new session (the demo's next loop) or a restart
      else return;                      // a sample seen already (replayed after a reconnect)
    }
    const i = this.head;
    const prev = (i - 1 + this.cap) % this.cap;
    const has = this.count > 0;
    for (let k = 0; k < 3; k++) {
      this.hand[i * 3 + k] = hand ? hand[k] : has ? this.hand[prev * 3 + k] : 0;
      this.bead[i * 3 + k] = bead ? bead[k] : has ? this.bead[prev * 3 + k] : 0;
    }
    this.t[i] = t;
    this.trial[i] = trial;
    this.phase[i] = phase;
    this.last[i] = last;
    this.head = (i + 1) % this.cap;
    this.count = Math.min(this.cap, this.count + 1);
  }

  /**
   * A frame whose newest sample is `t` arrived at wall time `now` (s): the estimate of the offset
   * follows the frames that come soonest (the least delayed), drifting later by 2 % so that a
   * server clock slower than the wall's is followed too; far off (a restart, fast pacing) it jumps.
   */
  arrived(t, now) {
    const lag = now - t;
    if (this.offset === null || Math.abs(lag - this.offset) > 0.5) {
      this.offset = lag;
    } else {
      this.offset = Math.min(lag, this.offset + 0.02 * Math.max(0, now - this.offsetAt));
    }
    this.offsetAt = now;
  }

  /** The session time drawn at wall time `now`, or null before any telemetry. */
  drawTime(now) {
    if (!this.count || this.offset === null) return null;
    const t = now - this.offset - DELAY_S;
    return Math.min(this.newest, Math.max(this.oldest, t));
  }

  /** The samples interpolated at session time t: this.out (reused), `has` false when empty. */
  at(t) {
    const o = this.out;
    if (!this.count || t === null) { o.has = false; return o; }
    // Newest first: the drawn time is almost always within the last few samples.
    let j = (this.head - 1 + this.cap) % this.cap;
    let n = 0;
    while (n < this.count - 1 && this.t[j] > t) { j = (j - 1 + this.cap) % this.cap; n++; }
    const k = n === 0 ? j : (j + 1) % this.cap; // the sample after j (j itself when t is at the end)
    const t0 = this.t[j];
    const t1 = this.t[k];
    const f = t1 > t0 ? Math.min(1, Math.max(0, (t - t0) / (t1 - t0))) : 0;
    for (let c = 0; c < 3; c++) {
      o.hand[c] = this.hand[j * 3 + c] + f * (this.hand[k * 3 + c] - this.hand[j * 3 + c]);
      o.bead[c] = this.bead[j * 3 + c] + f * (this.bead[k * 3 + c] - this.bead[j * 3 + c]);
    }
    // The trial and its phase change at a sample: no blending across a trial's start or end.
    const near = f < 1 ? j : k;
    o.trial = this.trial[near];
    o.last = this.last[near];
    o.phase = this.trial[j] === this.trial[k] ? this.phase[j] + f * (this.phase[k] - this.phase[j]) : this.phase[near];
    o.t = t;
    o.has = true;
    return o;
  }
}
