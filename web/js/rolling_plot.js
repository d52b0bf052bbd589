// A live plot (uPlot) of the last WINDOW_S seconds of session time. Samples are buffered by
// pushSample() and drawn by render() from the animation frame, at most once per frame; the
// buffers hold the window only, so memory stays flat over a session of any length. mark() puts
// a labelled vertical line at a moment (a therapist's change of assistance), kept while it is in
// the window.
import uPlot from '/vendor/uPlot.esm.js';

export const WINDOW_S = 10;

export class RollingPlot {
  /**
   * config: {height, yLabel, unit, digits, axisDigits (of the axis' numbers, default 0), minTop (the y range's least top),
   *          series: [{label, stroke, width, dash}]}
   */
  constructor(container, config) {
    this.container = container;
    this.config = config;
    this.columns = config.series.map(() => []);
    this.t = [];
    this.dirty = false;
    this.samplesPushed = 0; // samples received since the last reset
    this.updates = 0;       // setData calls
    this.marks = [];        // [{t, label}] in the window, drawn as vertical lines
    const width = Math.max(200, container.clientWidth);
    this.plot = new uPlot(this.options(width), [[], ...this.columns], container);
    this.resizer = new ResizeObserver(() => {
      const w = Math.max(200, Math.round(this.container.clientWidth));
      if (w !== this.plot.width) this.plot.setSize({ width: w, height: config.height });
    });
    this.resizer.observe(container);
  }

  options(width) {
    const c = this.config;
    const fmt = (u, v) => (v == null ? '—' : `${v.toFixed(c.digits)} ${c.unit}`);
    const axis = { stroke: '#52606d', grid: { stroke: '#e6ebf0' }, ticks: { stroke: '#d9e2ec' } };
    return {
      width, height: c.height,
      legend: { live: true },
      hooks: { draw: [(u) => this.drawMarks(u)] },
      cursor: { drag: { x: false, y: false } },
      scales: {
        x: { time: false, range: (u, min, max) => { const hi = Math.max(WINDOW_S, max ?? 0); return [hi - WINDOW_S, hi]; } },
        y: { range: (u, min, max) => [0, Math.max(c.minTop, (max ?? 0) * 1.15)] },
      },
      axes: [
        { ...axis, label: 'session time (s)', labelSize: 18, size: 34 },
        { ...axis, label: c.yLabel, labelSize: 18, size: 48, values: (u, vals) => vals.map((v) => v.toFixed(c.axisDigits ?? 0)) },
      ],
      series: [
        { label: 't (s)', value: (u, v) => (v == null ? '—' : v.toFixed(2)) },
        ...c.series.map((s) => ({ label: s.label, stroke: s.stroke, width: s.width ?? 2, dash: s.dash, value: fmt, points: { show: false } })),
      ],
    };
  }

  /** A labelled vertical line at session time t (kept while t is in the window). */
  mark(t, label) {
    this.marks.push({ t, label });
    this.dirty = true;
  }

  drawMarks(u) {
    const { ctx } = u;
    const top = u.bbox.top;
    const bottom = u.bbox.top + u.bbox.height;
    const dpr = u.bbox.width / Math.max(1, u.over.clientWidth || u.bbox.width);
    ctx.save();
    ctx.strokeStyle = '#2563eb'; ctx.fillStyle = '#1e40af'; ctx.lineWidth = dpr; ctx.setLineDash([4 * dpr, 3 * dpr]);
    ctx.font = `${11 * dpr}px system-ui, sans-serif`; ctx.textBaseline = 'top'; ctx.textAlign = 'left';
    this.marks.forEach((m, k) => {
      const x = u.valToPos(m.t, 'x', true);
      if (!(x >= u.bbox.left && x <= u.bbox.left + u.bbox.width)) return;
      ctx.beginPath(); ctx.moveTo(x, top); ctx.lineTo(x, bottom); ctx.stroke();
      // Labels of changes close together are stacked, not drawn over each other.
      ctx.fillText(m.label, x + 3 * dpr, top + (2 + 13 * (k % 3)) * dpr);
    });
    ctx.restore();
  }

  reset() {
    this.marks = [];
    this.t = [];
    this.columns = this.config.series.map(() => []);
    this.samplesPushed = 0;
    this.dirty = true;
  }

  /** One sample at session time t; values in the order of config.series (null: a gap). */
  pushSample(t, values) {
    if (this.t.length && t < this.t[this.t.length - 1]) return; // out of order / replay
    this.t.push(t);
    values.forEach((v, k) => this.columns[k].push(typeof v === 'number' && Number.isFinite(v) ? v : null));
    this.samplesPushed++;
    this.dirty = true;
    if (t - this.t[0] > WINDOW_S + 1.5) this.trim(); // bounded even while nothing draws
  }

  /** Drops what has left the window (plus a little margin). */
  trim() {
    const cut = this.t.length ? this.t[this.t.length - 1] - WINDOW_S - 0.5 : 0;
    let k = 0;
    while (k < this.t.length && this.t[k] < cut) k++;
    if (k) { this.t.splice(0, k); for (const col of this.columns) col.splice(0, k); }
    this.marks = this.marks.filter((m) => m.t >= cut);
  }

  render() {
    if (!this.dirty) return false;
    this.dirty = false;
    this.trim();
    this.plot.setData([this.t.slice(), ...this.columns.map((c) => c.slice())]);
    // Without the pointer over the plot, the legend shows the latest values.
    if (!(this.plot.cursor.left >= 0) && this.t.length) this.plot.setLegend({ idx: this.t.length - 1 });
    this.updates++;
    return true;
  }

  get points() { return this.plot.data?.[0]?.length ?? 0; }

  destroy() {
    this.resizer.disconnect();
    this.plot.destroy();
  }
}
