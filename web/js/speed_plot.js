// Live speed plot (uPlot): hand speed and bead speed in m/s over the last WINDOW_S seconds of
// session time. Samples are buffered by push() and drawn by render() from the animation frame.
import uPlot from '/vendor/uPlot.esm.js';

export const WINDOW_S = 10;

export class SpeedPlot {
  constructor(container) {
    this.container = container;
    this.t = []; this.hand = []; this.bead = [];
    this.prevBead = null; this.prevT = null;
    this.dirty = false;
    this.samplesPushed = 0; // hand-speed samples received since the last reset
    this.updates = 0;       // setData calls
    const width = Math.max(200, container.clientWidth);
    this.plot = new uPlot(this.options(width, 190), [[], [], []], container);
    this.resizer = new ResizeObserver(() => {
      const w = Math.max(200, Math.round(this.container.clientWidth));
      if (w !== this.plot.width) this.plot.setSize({ width: w, height: 190 });
    });
    this.resizer.observe(container);
  }

  options(width, height) {
    const fmt = (u, v) => (v == null ? '—' : `${v.toFixed(3)} m/s`);
    return {
      width, height,
      legend: { live: true },
      cursor: { drag: { x: false, y: false } },
      scales: {
        x: {
          time: false,
          range: (u, min, max) => {
            const hi = Math.max(WINDOW_S, max ?? 0);
            return [hi - WINDOW_S, hi];
          },
        },
        y: {
          range: (u, min, max) => [0, Math.max(0.2, (max ?? 0) * 1.15)],
        },
      },
      axes: [
        { label: 'session time (s)', labelSize: 18, size: 34, stroke: '#616e7c', grid: { stroke: '#e6ebf0' }, ticks: { stroke: '#d9e2ec' } },
        { label: 'speed (m/s)', labelSize: 18, size: 48, stroke: '#616e7c', grid: { stroke: '#e6ebf0' }, ticks: { stroke: '#d9e2ec' },
          values: (u, vals) => vals.map((v) => v.toFixed(2)) },
      ],
      series: [
        { label: 't (s)', value: (u, v) => (v == null ? '—' : v.toFixed(2)) },
        { label: 'Hand', stroke: '#1d4ed8', width: 2, value: fmt, points: { show: false } },
        { label: 'Bead', stroke: '#c05621', width: 1.5, dash: [6, 4], value: fmt, points: { show: false } },
      ],
    };
  }

  reset() {
    this.t = []; this.hand = []; this.bead = [];
    this.prevBead = null; this.prevT = null;
    this.samplesPushed = 0;
    this.dirty = true;
  }

  /** One telemetry frame: arrays t_s[], speed_m_per_s[], bead[[x,y,z]]. */
  push(ts, speeds, beads) {
    for (let i = 0; i < ts.length; i++) {
      const t = ts[i];
      if (this.t.length && t < this.t[this.t.length - 1]) continue; // out of order / replay
      let bs = null;
      const b = beads && beads[i];
      if (b && this.prevBead && this.prevT !== null) {
        const dt = t - this.prevT;
        if (dt > 0 && dt < 0.1) bs = Math.hypot(b[0] - this.prevBead[0], b[1] - this.prevBead[1], b[2] - this.prevBead[2]) / dt;
      }
      if (b) { this.prevBead = b; this.prevT = t; }
      this.t.push(t);
      this.hand.push(typeof speeds?.[i] === 'number' ? speeds[i] : null);
      this.bead.push(bs);
      this.samplesPushed++;
    }
    // keep the window (plus a little margin)
    const cut = this.t.length ? this.t[this.t.length - 1] - WINDOW_S - 0.5 : 0;
    let k = 0;
    while (k < this.t.length && this.t[k] < cut) k++;
    if (k) { this.t.splice(0, k); this.hand.splice(0, k); this.bead.splice(0, k); }
    this.dirty = true;
  }

  render() {
    if (!this.dirty) return false;
    this.dirty = false;
    this.plot.setData([this.t.slice(), this.hand.slice(), this.bead.slice()]);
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
