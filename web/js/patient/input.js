// What the person at the screen does, as a force on the simulated patient's hand, sent to the
// server at 100 Hz as {"type": "input", "seq": n, "force_n": [fx, fy, fz]} (robot frame, N):
// - pointer or touch on the room: a spring from the pointer's point on the horizontal plane
//   through the hand to the hand, F = k (p − hand), k = 200 N/m, at most 40 N;
// - arrow keys: a 15 N push that way while held (up: away from the patient), W / S or PageUp /
//   PageDown up and down;
// - a gamepad (Gamepad API, standard mapping): the left stick forward/back and sideways, the
//   right stick's y up and down, ±40 N at full tilt.
// Forces are taken in the screen's frame (mirrored for a left-affected arm) and turned back into
// the robot's before they are sent. Sent only while the page has the focus, is visible and the
// session takes input; zero when nothing is pressed; one zero when that ends. This computes the
// force (on each key, pointer move and animation frame); the link (link_host.js) sends it at
// 100 Hz off the main thread.
export const SPRING_N_PER_M = 200;
export const POINTER_CAP_N = 40;
export const KEY_FORCE_N = 15;
export const STICK_FORCE_N = 40;
const DEADZONE = 0.15;

const KEYS = {
  ArrowUp: [1, 0, 0], ArrowDown: [-1, 0, 0], ArrowLeft: [0, -1, 0], ArrowRight: [0, 1, 0],
  KeyW: [0, 0, 1], PageUp: [0, 0, 1], KeyS: [0, 0, -1], PageDown: [0, 0, -1],
};

const stick = (v) => {
  if (!Number.isFinite(v) || Math.abs(v) < DEADZONE) return 0;
  return Math.sign(v) * (Math.abs(v) - DEADZONE) / (1 - DEADZONE);
};

function capped(f, cap) {
  const n = Math.hypot(f[0], f[1], f[2]);
  return n > cap ? f.map((v) => (v * cap) / n) : f;
}

export class InputControl {
  /**
   * surface: the element pointers act on; pick(clientX, clientY, z): the screen-frame point under
   * the pointer at height z, or null; hand(): the drawn hand in the screen frame, or null;
   * mirrored(): a left-affected view; enabled(): the session takes input now; sink(forceRobot,
   * active): the force to send (robot frame, N) and whether to send it, on every change.
   */
  constructor({ surface, pick, hand, mirrored, enabled, sink }) {
    Object.assign(this, { surface, pick, hand, mirrored, enabled, sink });
    this.held = new Set();
    this.pointer = null; // {id, x, y}: client coordinates of the pointer pressed on the room
    this.focused = document.hasFocus();
    this.last = null;    // what the sink was last told: "fx,fy,fz,active"
    this.force = [0, 0, 0];
    this.source = 'none';
    this.stopped = false;
  }

  start() {
    const on = (node, type, fn, opts) => node.addEventListener(type, fn, opts);
    on(window, 'keydown', (e) => this.key(e, true));
    on(window, 'keyup', (e) => this.key(e, false));
    on(window, 'focus', () => { this.focused = true; this.update(); });
    on(window, 'blur', () => { this.focused = false; this.release(); this.update(); });
    on(document, 'visibilitychange', () => { if (document.hidden) this.release(); this.update(); });
    const s = this.surface;
    on(s, 'pointerdown', (e) => {
      if (e.button !== 0 && e.pointerType === 'mouse') return;
      this.focused = true;
      this.pointer = { id: e.pointerId, x: e.clientX, y: e.clientY };
      try { s.setPointerCapture(e.pointerId); } catch { /* not capturable: moves still come while over it */ }
      e.preventDefault();
      this.update();
    });
    on(s, 'pointermove', (e) => {
      if (this.pointer && this.pointer.id === e.pointerId) { this.pointer.x = e.clientX; this.pointer.y = e.clientY; this.update(); }
    });
    const up = (e) => { if (this.pointer && this.pointer.id === e.pointerId) { this.pointer = null; this.update(); } };
    on(s, 'pointerup', up);
    on(s, 'pointercancel', up);
    on(s, 'lostpointercapture', up);
  }

  stop() {
    this.stopped = true;
    this.release();
    this.update();
  }

  release() { this.held.clear(); this.pointer = null; }

  key(e, down) {
    if (e.target?.closest?.('input, textarea, select')) return;
    const code = KEYS[e.code] ? e.code : KEYS[e.key] ? e.key : null;
    if (!code) return;
    if (down) { this.held.add(code); this.focused = true; } else this.held.delete(code);
    e.preventDefault(); // no scrolling by the arrows
    this.update();
  }

  /** The force the person asks for now, in the screen's frame (N). */
  screenForce() {
    const f = [0, 0, 0];
    let source = 'none';
    if (this.held.size) {
      const d = [0, 0, 0];
      for (const k of this.held) for (let i = 0; i < 3; i++) d[i] += KEYS[k][i];
      const n = Math.hypot(d[0], d[1], d[2]);
      if (n > 0) { for (let i = 0; i < 3; i++) f[i] += (KEY_FORCE_N * d[i]) / n; source = 'keys'; }
    }
    const hand = this.hand();
    if (this.pointer && hand) {
      const p = this.pick(this.pointer.x, this.pointer.y, hand[2]);
      if (p) {
        const spring = capped([SPRING_N_PER_M * (p[0] - hand[0]), SPRING_N_PER_M * (p[1] - hand[1]), 0], POINTER_CAP_N);
        for (let i = 0; i < 3; i++) f[i] += spring[i];
        source = 'pointer';
      }
    }
    const pads = navigator.getGamepads ? [...navigator.getGamepads()].filter(Boolean) : [];
    for (const pad of pads) {
      const a = pad.axes || [];
      const g = [-stick(a[1]) * STICK_FORCE_N, stick(a[0]) * STICK_FORCE_N, -stick(a[3]) * STICK_FORCE_N];
      if (g.some((v) => v !== 0)) { for (let i = 0; i < 3; i++) f[i] += g[i]; source = 'gamepad'; }
    }
    this.source = source;
    return capped(f, STICK_FORCE_N);
  }

  active() {
    return !this.stopped && this.focused && !document.hidden && this.enabled();
  }

  /** Works out the force and tells the sink when it or whether to send changed. */
  update() {
    const active = this.active();
    const screen = active ? this.screenForce() : [0, 0, 0];
    if (!active) this.source = 'none';
    // The screen's frame back to the robot's: a mirrored view flips y.
    const robot = [screen[0], this.mirrored() ? -screen[1] : screen[1], screen[2]].map((v) => Math.round(v * 100) / 100 + 0);
    this.force = robot;
    const key = `${robot.join(',')},${active}`;
    if (key === this.last) return;
    this.last = key;
    this.sink(robot, active);
  }
}
