// A patient's calibrated reach (docs/api.md "Reach calibration": {centre, axes, semi_axes_m},
// the ellipsoid of engine/analysis/reach_workspace.cpp) for drawing: how far it reaches along a
// direction, and its outline in a view's plane through its centre. Pure functions, no DOM.

const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];

/** The distance from the centre to the ellipsoid's surface along `direction` (any length > 0). */
export function reachAlong(w, direction) {
  const n = Math.hypot(...direction);
  if (!(n > 0)) return 0;
  const d = direction.map((v) => v / n);
  let s = 0;
  for (let i = 0; i < 3; i++) s += (dot(d, w.axes[i]) / w.semi_axes_m[i]) ** 2;
  return s > 0 ? 1 / Math.sqrt(s) : 0;
}

/**
 * The outline in the plane of world axes `u` and `v` (0 x, 1 y, 2 z) through the centre, as
 * `steps` world points [x, y, z].
 */
export function reachOutline(w, u, v, steps = 72) {
  const out = [];
  for (let i = 0; i < steps; i++) {
    const a = (2 * Math.PI * i) / steps;
    const d = [0, 0, 0];
    d[u] = Math.cos(a);
    d[v] = Math.sin(a);
    const r = reachAlong(w, d);
    out.push(w.centre.map((c, k) => c + r * d[k]));
  }
  return out;
}

/** The reach in the patient's words, cm: "forward 17, back 16, left 20, right 20, up 19, down 18". */
export function reachSummary(reachM) {
  const cm = (k) => `${k} ${Math.round(reachM[k] * 100)}`;
  return ['forward', 'back', 'left', 'right', 'up', 'down'].map(cm).join(', ') + ' cm';
}
