// A patient's progress over sessions (GET /api/patients/{id}/progress): one small uPlot chart per
// key metric, the session's median over its movements, oldest session first. Sessions without
// the metric leave a gap. Which way is better is said under each chart.
import uPlot from '/vendor/uPlot.esm.js';
import { el, CM_PER_M } from './dom.js';

// The metrics shown, in order, with how to read them (docs/api.md "Sessions" and "bead analyze").
const CHARTS = [
  { key: 'movement_time_s', label: 'Movement time', unit: 's', better: 'lower is faster' },
  { key: 'peak_speed_m_per_s', label: 'Peak speed', unit: 'cm/s', scale: CM_PER_M, better: 'higher is faster' },
  { key: 'sparc', label: 'Smoothness (SPARC)', unit: '', better: 'closer to 0 is smoother' },
  { key: 'ldlj', label: 'Log dimensionless jerk', unit: '', better: 'closer to 0 is smoother' },
  { key: 'path_length_ratio', label: 'Path length ratio', unit: '', better: '1 is a straight path' },
  { key: 'endpoint_error_m', label: 'Missed the target by', unit: 'cm', scale: CM_PER_M, better: 'lower is more accurate' },
  { key: 'min_jerk_fit.residual_area_m2', label: 'Fit to a smooth reach', unit: 'cm²', scale: 1e4, better: 'below 50 cm² is one smooth movement' },
  { key: 'assistance_ratio', label: 'Robot share of the work', unit: '%', scale: 100, better: 'lower is more independent' },
  { key: 'reaction_time_s', label: 'Reaction time', unit: 's', better: 'lower is quicker' },
  { key: 'choice_correct', label: 'Fork choices right', unit: '%', scale: 100, better: 'higher is better' },
];

export class ProgressCharts {
  constructor(container) {
    this.container = container;
    this.plots = [];
  }

  clear() {
    for (const p of this.plots) p.destroy();
    this.plots = [];
    this.container.replaceChildren();
  }

  /** progress: the API answer. Returns the number of charts drawn. */
  show(progress) {
    this.clear();
    const sessions = progress?.sessions || [];
    const withTrials = sessions.filter((s) => s.medians && Object.keys(s.medians).length);
    if (!withTrials.length) {
      this.container.append(el('p', { class: 'muted small' }, 'Progress charts appear once a session has analysed movements.'));
      return 0;
    }
    const x = withTrials.map((_, i) => i + 1);
    const width = Math.max(220, Math.min(340, Math.floor((this.container.clientWidth || 700) / 2) - 16));
    for (const c of CHARTS) {
      const y = withTrials.map((s) => (typeof s.medians[c.key] === 'number' ? s.medians[c.key] * (c.scale || 1) : null));
      if (y.every((v) => v === null)) continue;
      const box = el('figure', { class: 'progress-chart', dataset: { testid: 'progress-chart', metric: c.key } },
        el('figcaption', {}, el('strong', {}, c.label), c.unit ? ` (${c.unit})` : '', el('span', { class: 'muted small' }, ` — ${c.better}`)));
      this.container.append(box);
      const axis = { stroke: '#52606d', grid: { stroke: '#e6ebf0' }, ticks: { stroke: '#d9e2ec' } };
      const plot = new uPlot({
        width, height: 140,
        legend: { show: false },
        cursor: { drag: { x: false, y: false } },
        scales: { x: { time: false, range: (u, lo, hi) => [0.5, Math.max(hi, 1) + 0.5] } },
        axes: [
          { ...axis, label: 'session', labelSize: 14, size: 28, incrs: [1, 2, 5, 10, 20, 50],
            values: (u, vals) => vals.map((v) => (Number.isInteger(v) && withTrials[v - 1] ? `#${withTrials[v - 1].session_id}` : '')) },
          { ...axis, size: 48, values: (u, vals) => vals.map((v) => fmtTick(v)) },
        ],
        series: [{}, { label: c.label, stroke: '#0b6e79', width: 2, spanGaps: false, points: { show: true, size: 6, fill: '#0b6e79' } }],
      }, [x, y], box);
      this.plots.push(plot);
    }
    return this.plots.length;
  }
}

function fmtTick(v) {
  const a = Math.abs(v);
  if (a !== 0 && (a < 0.01 || a >= 1e4)) return v.toExponential(1);
  return String(Number(v.toFixed(a < 1 ? 3 : 2)));
}
