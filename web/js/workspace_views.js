// Top and side views of the robot's workspace on <canvas>.
// Robot base frame (docs/api.md): x forward (away from the patient, toward the robot),
// y to the patient's right, z up; origin at the workspace centre.
//   Top view:  +x up the screen (toward the robot), +y to the right (the patient's right,
//              as seen by a therapist standing behind the patient).
//   Side view: +x to the right (toward the robot), +z up.

import { reachAlong, reachOutline } from './reach_outline.js';

export const WORKSPACE = Object.freeze({
  axisX: 0.46,   // column axis, m in front of the workspace centre
  rMin: 0.28,    // radial extension, m from the column axis
  rMax: 0.64,
  rot: 0.5,      // base rotation, ±rad
  zMin: -0.2,    // vertical travel, m
  zMax: 0.2,
  wall: 0.01,    // the soft wall's band inside the limits: plan points keep clear of it
});

/**
 * Whether a plan may use the point [x, y, z]: inside the cylinder segment and clear of the soft
 * wall's band (the server has the last word).
 */
export function inWorkspace(p, W = WORKSPACE) {
  if (!Array.isArray(p) || p.length !== 3 || !p.every(Number.isFinite)) return false;
  const dx = W.axisX - p[0];
  const r = Math.hypot(dx, p[1]);
  const th = Math.atan2(p[1], dx);
  const m = W.wall - 1e-9;
  return r >= W.rMin + m && r <= W.rMax - m && Math.abs(th) <= W.rot - m / Math.max(r, 1e-6) &&
    p[2] >= W.zMin + m && p[2] <= W.zMax - m;
}

/**
 * Why the point [x, y, z] is outside what a plan may use, in a therapist's words and units (as
 * the server says it, engine/device/workspace.cpp), or null when inWorkspace(p) holds.
 */
export function reachProblem(p, W = WORKSPACE) {
  if (inWorkspace(p, W)) return null;
  if (!Array.isArray(p) || p.length !== 3 || !p.every(Number.isFinite)) return 'it is not a point';
  const cm = (v) => (v * 100).toFixed(1);
  const dx = W.axisX - p[0];
  const r = Math.hypot(dx, p[1]);
  const th = Math.atan2(p[1], dx);
  const rLo = W.rMin + W.wall; const rHi = W.rMax - W.wall;
  const rot = W.rot - W.wall / Math.max(r, 1e-6);
  const zHi = W.zMax - W.wall;
  if (r < rLo || r > rHi) return `it is ${cm(r)} cm from the robot's column axis; the robot reaches ${cm(rLo)} to ${cm(rHi)} cm from it`;
  const deg = (a) => ((Math.abs(a) * 180) / Math.PI).toFixed(0);
  if (Math.abs(th) > rot) return `it needs the robot to turn ${deg(th)}°, and the robot turns at most ±${deg(rot)}°`;
  return `it is ${cm(Math.abs(p[2]))} cm ${p[2] > 0 ? 'above' : 'below'} the centre; the robot moves ${cm(zHi)} cm up or down`;
}

const COLORS = {
  outside: '#c81e1e',
  grid: '#e6ebf0',
  gridAxis: '#cbd5df',
  wsFill: 'rgba(11, 110, 121, 0.06)',
  wsLine: '#7ba8ae',
  column: '#9aa5b1',
  label: '#616e7c',
  pathAll: '#c3ccd6',
  path: '#0b6e79',
  target: '#0b6e79',
  targetDone: '#9aa5b1',
  start: '#3e4c59',
  hand: '#1d4ed8',
  handTrail: '29, 78, 216',
  bead: '#c05621',
  ball: '#d97706',
  beadTrail: '192, 86, 33',
  placing: '#7c3aed',
  reach: '#2563eb',
  reachFill: 'rgba(37, 99, 235, 0.07)',
  reachPoint: 'rgba(37, 99, 235, 0.45)',
};

const TOP_BOUNDS = { u0: -0.36, u1: 0.36, v0: -0.23, v1: 0.53 };  // u = y, v = x
const SIDE_BOUNDS = { u0: -0.23, u1: 0.53, v0: -0.25, v1: 0.25 }; // u = x, v = z

class View {
  constructor(canvas, bounds, project) {
    this.canvas = canvas;
    this.ctx = canvas.getContext('2d');
    this.bounds = bounds;
    this.project = project; // [x, y, z] → [u, v]
    this.cssW = 0; this.cssH = 0; this.scale = 1; this.ox = 0; this.oy = 0;
  }

  /** Matches the backing store to the CSS size; returns true when it changed. */
  fit() {
    const dpr = window.devicePixelRatio || 1;
    const w = Math.max(50, Math.round(this.canvas.clientWidth));
    const h = Math.max(50, Math.round(this.canvas.clientHeight));
    if (w === this.cssW && h === this.cssH && this.canvas.width === Math.round(w * dpr)) return false;
    this.cssW = w; this.cssH = h;
    this.canvas.width = Math.round(w * dpr);
    this.canvas.height = Math.round(h * dpr);
    this.ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    const { u0, u1, v0, v1 } = this.bounds;
    const pad = 14;
    this.scale = Math.min((w - 2 * pad) / (u1 - u0), (h - 2 * pad) / (v1 - v0));
    this.ox = w / 2 - ((u0 + u1) / 2) * this.scale;
    this.oy = h / 2 + ((v0 + v1) / 2) * this.scale;
    return true;
  }

  /** world point → canvas CSS pixels */
  px(p) {
    const [u, v] = this.project(p);
    return [this.ox + u * this.scale, this.oy - v * this.scale];
  }

  uv(u, v) { return [this.ox + u * this.scale, this.oy - v * this.scale]; }

  /** canvas CSS pixels → [u, v] (world metres along the view's axes) */
  at(px, py) { return [(px - this.ox) / this.scale, (this.oy - py) / this.scale]; }

  grid(step = 0.1) {
    const { ctx } = this;
    const { u0, u1, v0, v1 } = this.bounds;
    ctx.lineWidth = 1;
    for (let u = Math.ceil(u0 / step) * step; u <= u1 + 1e-9; u += step) {
      ctx.strokeStyle = Math.abs(u) < 1e-9 ? COLORS.gridAxis : COLORS.grid;
      const [x] = this.uv(u, 0);
      ctx.beginPath(); ctx.moveTo(Math.round(x) + 0.5, 0); ctx.lineTo(Math.round(x) + 0.5, this.cssH); ctx.stroke();
    }
    for (let v = Math.ceil(v0 / step) * step; v <= v1 + 1e-9; v += step) {
      ctx.strokeStyle = Math.abs(v) < 1e-9 ? COLORS.gridAxis : COLORS.grid;
      const [, y] = this.uv(0, v);
      ctx.beginPath(); ctx.moveTo(0, Math.round(y) + 0.5); ctx.lineTo(this.cssW, Math.round(y) + 0.5); ctx.stroke();
    }
  }

  text(str, x, y, align = 'left', color = COLORS.label, font = '11px system-ui, sans-serif') {
    const { ctx } = this;
    ctx.fillStyle = color; ctx.font = font; ctx.textAlign = align; ctx.textBaseline = 'middle';
    ctx.fillText(str, x, y);
  }

  polyline(points, color, width = 1.5, dash = []) {
    if (points.length < 2) return;
    const { ctx } = this;
    ctx.strokeStyle = color; ctx.lineWidth = width; ctx.setLineDash(dash);
    ctx.beginPath();
    points.forEach((p, i) => { const [x, y] = this.px(p); if (i) ctx.lineTo(x, y); else ctx.moveTo(x, y); });
    ctx.stroke(); ctx.setLineDash([]);
  }

  arrow(from, to, color) {
    const [x0, y0] = this.px(from); const [x1, y1] = this.px(to);
    const len = Math.hypot(x1 - x0, y1 - y0);
    const { ctx } = this;
    if (len < 3) return;
    ctx.strokeStyle = color; ctx.lineWidth = 2; ctx.setLineDash([6, 4]);
    ctx.beginPath(); ctx.moveTo(x0, y0); ctx.lineTo(x1, y1); ctx.stroke(); ctx.setLineDash([]);
    const a = Math.atan2(y1 - y0, x1 - x0); const h = 9;
    const mx = x0 + (x1 - x0) * 0.6; const my = y0 + (y1 - y0) * 0.6;
    ctx.fillStyle = color; ctx.beginPath();
    ctx.moveTo(mx + h * Math.cos(a), my + h * Math.sin(a));
    ctx.lineTo(mx - h * 0.6 * Math.cos(a) - h * 0.55 * Math.sin(a), my - h * 0.6 * Math.sin(a) + h * 0.55 * Math.cos(a));
    ctx.lineTo(mx - h * 0.6 * Math.cos(a) + h * 0.55 * Math.sin(a), my - h * 0.6 * Math.sin(a) - h * 0.55 * Math.cos(a));
    ctx.closePath(); ctx.fill();
  }

  trail(points, rgb, width) {
    const { ctx } = this;
    const n = points.length;
    if (n < 2) return;
    ctx.lineWidth = width; ctx.lineCap = 'round';
    let [px0, py0] = this.px(points[0]);
    for (let i = 1; i < n; i++) {
      const [x, y] = this.px(points[i]);
      ctx.strokeStyle = `rgba(${rgb}, ${(0.08 + 0.72 * (i / n)).toFixed(3)})`;
      ctx.beginPath(); ctx.moveTo(px0, py0); ctx.lineTo(x, y); ctx.stroke();
      px0 = x; py0 = y;
    }
    ctx.lineCap = 'butt';
  }
}

function annularSector(view, W) {
  // outline of the cylinder segment seen from above, in world (x, y)
  const pts = [];
  const n = 40;
  for (let i = 0; i <= n; i++) {
    const th = -W.rot + (2 * W.rot * i) / n;
    pts.push([W.axisX - W.rMax * Math.cos(th), W.rMax * Math.sin(th), 0]);
  }
  for (let i = n; i >= 0; i--) {
    const th = -W.rot + (2 * W.rot * i) / n;
    pts.push([W.axisX - W.rMin * Math.cos(th), W.rMin * Math.sin(th), 0]);
  }
  return pts;
}

/**
 * Draws both views from a scene: { plan, movements, currentMovement, hand, bead, ball,
 * handTrail, beadTrail, paths: [{points, color, width, dash}], placing, reach, reachPoints }.
 * `reach`: a patient's calibrated reach (web/js/reach_outline.js), drawn as its outline;
 * `reachPoints`: the points it was fitted to. Returns the canvas positions of the hand (for the test hook).
 * `placing`: the point a click would place, ringed.
 */
export class WorkspaceViews {
  constructor(topCanvas, sideCanvas) {
    this.top = new View(topCanvas, TOP_BOUNDS, (p) => [p[1], p[0]]);
    this.side = new View(sideCanvas, SIDE_BOUNDS, (p) => [p[0], p[2]]);
  }

  /**
   * The world point under canvas CSS pixel (px, py) of view `name` ('top' or 'side'): the top
   * view gives x and y, the side view x and z; the other coordinate is `keep`'s.
   * `fitted` is true when the view had to be sized first (then it needs drawing again).
   */
  pointAt(name, px, py, keep) {
    const view = name === 'top' ? this.top : this.side;
    const fitted = view.fit();
    const [u, v] = view.at(px, py);
    return { point: name === 'top' ? [v, u, keep[2]] : [u, keep[1], v], fitted };
  }

  /** Canvas CSS pixels of the world origin and pixels per metre, for each view (the test hook). */
  mapping() {
    const m = (view) => ({ ox: view.ox, oy: view.oy, scale: view.scale });
    return { top: m(this.top), side: m(this.side) };
  }

  draw(scene) {
    this.top.fit(); this.side.fit();
    const out = {};
    for (const [name, view] of [['top', this.top], ['side', this.side]]) {
      const { ctx } = view;
      ctx.clearRect(0, 0, view.cssW, view.cssH);
      view.grid();
      if (name === 'top') this.drawTopWorkspace(view); else this.drawSideWorkspace(view);
      if (scene.reach) this.drawReach(view, name, scene.reach);
      for (const p of scene.reachPoints || []) {
        const [x, y] = view.px(p);
        ctx.fillStyle = COLORS.reachPoint; ctx.fillRect(x - 1, y - 1, 2, 2);
      }
      this.drawPlan(view, scene);
      if (Array.isArray(scene.placing)) {
        const [x, y] = view.px(scene.placing);
        ctx.strokeStyle = COLORS.placing; ctx.lineWidth = 2; ctx.setLineDash([3, 3]);
        ctx.beginPath(); ctx.arc(x, y, 12, 0, 2 * Math.PI); ctx.stroke(); ctx.setLineDash([]);
        ctx.beginPath(); ctx.moveTo(x - 17, y); ctx.lineTo(x - 8, y); ctx.moveTo(x + 8, y); ctx.lineTo(x + 17, y);
        ctx.moveTo(x, y - 17); ctx.lineTo(x, y - 8); ctx.moveTo(x, y + 8); ctx.lineTo(x, y + 17); ctx.stroke();
      }
      for (const p of scene.paths || []) view.polyline(p.points, p.color, p.width ?? 2, p.dash ?? []);
      view.trail(scene.beadTrail || [], COLORS.beadTrail, 1.5);
      view.trail(scene.handTrail || [], COLORS.handTrail, 2.5);
      if (scene.bead && scene.hand) view.polyline([scene.bead, scene.hand], '#9aa5b1', 1, [2, 2]);
      if (scene.bead) {
        const [x, y] = view.px(scene.bead);
        ctx.strokeStyle = COLORS.bead; ctx.lineWidth = 2.5;
        ctx.beginPath(); ctx.arc(x, y, 8, 0, 2 * Math.PI); ctx.stroke();
      }
      if (scene.hand) {
        const [x, y] = view.px(scene.hand);
        ctx.fillStyle = COLORS.hand; ctx.strokeStyle = '#fff'; ctx.lineWidth = 2;
        ctx.beginPath(); ctx.arc(x, y, 5.5, 0, 2 * Math.PI); ctx.fill(); ctx.stroke();
        out[name] = { px: +x.toFixed(1), py: +y.toFixed(1) };
      }
    }
    return out;
  }

  drawTopWorkspace(view) {
    const W = WORKSPACE; const { ctx } = view;
    const pts = annularSector(view, W).map((p) => view.px(p));
    ctx.fillStyle = COLORS.wsFill; ctx.strokeStyle = COLORS.wsLine; ctx.lineWidth = 1.5;
    ctx.beginPath(); pts.forEach(([x, y], i) => (i ? ctx.lineTo(x, y) : ctx.moveTo(x, y))); ctx.closePath();
    ctx.fill(); ctx.stroke();
    // robot column
    const [cx, cy] = view.px([W.axisX, 0, 0]);
    ctx.fillStyle = COLORS.column; ctx.beginPath(); ctx.arc(cx, cy, 0.035 * view.scale, 0, 2 * Math.PI); ctx.fill();
    view.text('robot column', cx + 0.05 * view.scale, cy, 'left');
    const [, yb] = view.uv(0, view.bounds.v0);
    view.text('patient', view.cssW / 2, yb - 2, 'center');
    view.text('+x', view.cssW / 2 + 8, 10, 'left');
    view.text('+y (patient\u2019s right) \u2192', view.cssW - 6, view.cssH - 10, 'right');
    view.text('TOP', 8, 12, 'left', '#3e4c59', '600 11px system-ui, sans-serif');
  }

  drawSideWorkspace(view) {
    const W = WORKSPACE; const { ctx } = view;
    const x0 = W.axisX - W.rMax; const x1 = W.axisX - W.rMin * Math.cos(W.rot);
    const [a, b] = view.uv(x0, W.zMax); const [c, d] = view.uv(x1, W.zMin);
    ctx.fillStyle = COLORS.wsFill; ctx.strokeStyle = COLORS.wsLine; ctx.lineWidth = 1.5;
    ctx.fillRect(a, b, c - a, d - b); ctx.strokeRect(a, b, c - a, d - b);
    // reach at y = 0 (straight ahead): from axis - rMax to axis - rMin
    const [e] = view.uv(W.axisX - W.rMin, 0);
    ctx.setLineDash([3, 3]); ctx.beginPath(); ctx.moveTo(e, b); ctx.lineTo(e, d); ctx.stroke(); ctx.setLineDash([]);
    // column
    const [cx0, cy0] = view.uv(W.axisX - 0.03, W.zMax + 0.04); const [cx1, cy1] = view.uv(W.axisX + 0.03, W.zMin - 0.04);
    ctx.fillStyle = COLORS.column; ctx.fillRect(cx0, cy0, cx1 - cx0, cy1 - cy0);
    view.text('robot', cx0 - 4, cy0 + 6, 'right');
    view.text('patient', 6, view.cssH / 2, 'left');
    view.text('+x \u2192', view.cssW - 6, view.cssH - 10, 'right');
    view.text('+z', view.uv(0, 0)[0] + 6, 10, 'left');
    view.text('SIDE', 8, 12, 'left', '#3e4c59', '600 11px system-ui, sans-serif');
  }

  /** The patient's calibrated reach: its outline through its centre, dashed. */
  drawReach(view, name, reach) {
    const pts = (name === 'top' ? reachOutline(reach, 1, 0) : reachOutline(reach, 0, 2)).map((p) => view.px(p));
    const { ctx } = view;
    ctx.fillStyle = COLORS.reachFill; ctx.strokeStyle = COLORS.reach; ctx.lineWidth = 1.5; ctx.setLineDash([5, 3]);
    ctx.beginPath(); pts.forEach(([x, y], i) => (i ? ctx.lineTo(x, y) : ctx.moveTo(x, y))); ctx.closePath();
    ctx.fill(); ctx.stroke(); ctx.setLineDash([]);
    const [lx, ly] = view.px(reach.centre);
    view.text('patient\u2019s reach', lx, ly - reachAlong(reach, name === 'top' ? [1, 0, 0] : [0, 0, 1]) * view.scale - 8, 'center', COLORS.reach);
  }

  drawPlan(view, scene) {
    const { ctx } = view;
    const movements = scene.movements || [];
    // every planned movement, faintly
    // (sampled by the server when it has previewed them: an up-and-over is not a line)
    for (const m of movements) view.polyline(m.points || m.path?.position || [m.from, m.to], COLORS.pathAll, 1);
    // the current (or next) movement, clearly
    const cur = scene.currentMovement;
    if (cur) view.arrow(cur.from, cur.to, COLORS.path);
    // start points: where each exercise's movements begin
    const starts = new Map();
    for (const m of movements.length ? movements.filter((mv) => !mv.is_return) : []) if (Array.isArray(m.from)) starts.set(m.from.join(','), m.from);
    for (const ex of scene.plan?.exercises || []) {
      const s = ex.start || ex.from || [0, 0, 0];
      starts.set(s.join(','), s);
    }
    for (const s of starts.values()) {
      const [x, y] = view.px(s);
      ctx.fillStyle = COLORS.start; ctx.fillRect(x - 4, y - 4, 8, 8);
    }
    // an intercept's ball: its planned flight, and where it is now
    for (const m of movements) if (m.ball?.position) view.polyline(m.ball.position, COLORS.ball, 1, [4, 3]);
    if (scene.ball) {
      const [x, y] = view.px(scene.ball);
      ctx.fillStyle = COLORS.ball; ctx.beginPath(); ctx.arc(x, y, 7, 0, 2 * Math.PI); ctx.fill();
    }
    // targets, numbered in the order the movements reach them (a fork's offered ones each)
    const targets = [];
    const seen = (t) => targets.some((u) => sameP(u, t));
    for (const m of movements) {
      if (m.is_return) continue;
      for (const t of m.targets || [m.to]) if (Array.isArray(t) && t.length === 3 && !seen(t)) targets.push(t);
    }
    if (!movements.length) for (const ex of scene.plan?.exercises || []) for (const t of ex.targets || []) if (Array.isArray(t) && t.length === 3 && !seen(t)) targets.push(t);
    targets.forEach((t, k) => {
      const [x, y] = view.px(t);
      const isCur = cur && !cur.is_return && ((cur.targets || [cur.to]).some((u) => sameP(u, t)));
      const outside = !inWorkspace(t);
      ctx.strokeStyle = outside ? COLORS.outside : isCur ? COLORS.target : COLORS.targetDone;
      ctx.fillStyle = isCur ? 'rgba(11, 110, 121, 0.18)' : 'rgba(255,255,255,0.8)';
      ctx.lineWidth = isCur ? 2.5 : 1.5;
      const r = Math.max(7, 0.015 * view.scale);
      ctx.beginPath(); ctx.arc(x, y, r, 0, 2 * Math.PI); ctx.fill(); ctx.stroke();
      view.text(String(k + 1), x + r + 3, y - r, 'left', outside ? COLORS.outside : isCur ? COLORS.target : COLORS.label,
        '600 11px system-ui, sans-serif');
    });
  }
}

function sameP(a, b) {
  return Array.isArray(a) && Array.isArray(b) && a.every((v, i) => Math.abs(v - b[i]) < 1e-9);
}
