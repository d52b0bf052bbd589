// The planned speed profile of a plan (uPlot), from POST /api/trajectories/preview samples laid
// end to end on plan time, rests included. Static: redrawn only when the plan changes.
import uPlot from '/vendor/uPlot.esm.js';
import { CM_PER_M } from './dom.js';

export class PlannedSpeedPlot {
  constructor(container) {
    this.container = container;
    const width = Math.max(200, container.clientWidth);
    this.plot = new uPlot(this.options(width, 150), [[], []], container);
    this.resizer = new ResizeObserver(() => {
      const w = Math.max(200, Math.round(this.container.clientWidth));
      if (w !== this.plot.width) this.plot.setSize({ width: w, height: 150 });
    });
    this.resizer.observe(container);
  }

  options(width, height) {
    const axis = { stroke: '#616e7c', grid: { stroke: '#e6ebf0' }, ticks: { stroke: '#d9e2ec' } };
    return {
      width, height,
      legend: { show: false },
      cursor: { drag: { x: false, y: false } },
      scales: { x: { time: false }, y: { range: (u, min, max) => [0, Math.max(10, (max ?? 0) * 1.15)] } },
      axes: [
        { ...axis, label: 'plan time (s)', labelSize: 16, size: 30 },
        { ...axis, label: 'cm/s', labelSize: 16, size: 44, values: (u, vals) => vals.map((v) => v.toFixed(0)) },
      ],
      series: [{}, { label: 'Planned speed', stroke: '#0b6e79', width: 2, points: { show: false } }],
    };
  }

  /** previews: [{ start_s, preview: {t, speed} }] in plan order. */
  show(previews) {
    const t = []; const v = [];
    for (const { start_s: s, preview } of previews) {
      for (let i = 0; i < preview.t.length; i++) { t.push(s + preview.t[i]); v.push(preview.speed[i] * CM_PER_M); }
    }
    this.plot.setData([t, v]);
  }

  get points() { return this.plot.data?.[0]?.length ?? 0; }
}
