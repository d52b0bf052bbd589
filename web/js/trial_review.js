// The session review of one trial: its recorded hand path against the planned path and the
// minimum-jerk model fitted from onset to the PMV (Fligge eq 6), in the top and side views,
// and their speeds over the trial (GET /api/sessions/{id}/trials/{index}/path), with the
// trial's events.
import uPlot from '/vendor/uPlot.esm.js';
import { api } from './api.js';
import { $, el, fmtClock, fmtNum, CM_PER_M } from './dom.js';
import { WorkspaceViews } from './workspace_views.js';

const COLORS = { hand: '#1d4ed8', planned: '#0b6e79', fit: '#b45309' };

export class TrialReview {
  constructor(hooks) {
    this.hooks = hooks;
    this.views = null;
    this.plot = null;
    this.generation = 0;
    this.shown = null; // {sessionId, index, answer}
  }

  hide() {
    this.generation++;
    this.shown = null;
    $('#trial-review').hidden = true;
    this.hooks.reviewTrial = null;
  }

  async show(sessionId, trial, session) {
    const generation = ++this.generation;
    const box = $('#trial-review');
    box.hidden = false;
    $('#review-title').textContent = `Trial ${trial.index + 1}: ${trial.is_return ? 'back to the start' : `${trial.kind} · ${trial.mode}`}`;
    $('#review-summary').textContent = 'Loading the recorded path…';
    let answer;
    try {
      answer = await api.trialPath(sessionId, trial.index);
    } catch (err) {
      if (generation === this.generation) $('#review-summary').textContent = `Could not load the trial's path: ${err.message}`;
      return;
    }
    if (generation !== this.generation) return;
    this.shown = { sessionId, index: trial.index, answer, session };
    this.draw();
    const fit = answer.fit;
    $('#review-summary').textContent = [
      `${fmtClock(answer.start_s)}–${fmtClock(answer.end_s)} session time`,
      `outcome ${trial.outcome}`,
      `peak speed ${fmtNum(trial.peak_speed_m_per_s, 1, CM_PER_M)} cm/s`,
      fit ? `minimum-jerk fit residual ${fmtNum(fit.residual_area_m2 * 1e4, 2)} cm² (${fit.adequate ? 'adequate' : 'not adequate'}; onset ${fmtNum(fit.onset_s, 2)} s, `
        + `${trial.metrics?.pmv?.distinct === false ? `no distinct PMV: one sub-movement, fitted to its end ${fmtNum(fit.pmv_s, 2)} s` : `PMV ${fmtNum(fit.pmv_s, 2)} s`})`
        : 'no minimum-jerk fit (the hand did not move)',
      ...(trial.metrics?.interception?.pmv_to_ip_s != null
        ? [`caught ${fmtNum(trial.metrics.interception.pmv_to_ip_s, 2)} s after the PMV, ${fmtNum(trial.metrics.interception.pmv_to_ip_m * 1000, 0)} mm from it`] : []),
    ].join(' · ');
    $('#review-events').replaceChildren(...(answer.events || []).map((e) => el('li', {}, el('span', { class: 'num' }, fmtClock(e.t_s)), ` ${e.kind}`,
      e.state ? ` → ${e.state}` : '', typeof e.value === 'number' && e.value !== 0 ? ` (${fmtNum(e.value, 3)})` : '')));
    this.hooks.reviewTrial = trial.index;
    this.hooks.reviewPoints = answer.position.length;
    box.scrollIntoView({ block: 'nearest' });
  }

  draw() {
    if (!this.shown) return;
    const { answer, session } = this.shown;
    if (!this.views) this.views = new WorkspaceViews($('#review-top'), $('#review-side'));
    const paths = [{ points: answer.planned?.position || [], color: COLORS.planned, width: 2, dash: [6, 4] }];
    if (answer.fit) paths.push({ points: answer.fit.position, color: COLORS.fit, width: 2.5 });
    paths.push({ points: answer.position, color: COLORS.hand, width: 2 });
    this.views.draw({ plan: session?.plan, movements: [], paths, hand: answer.position[answer.position.length - 1] });
    // Speeds on one time axis (s from the trial's start), gaps where a series has no sample.
    const t0 = answer.start_s;
    const rows = new Map();
    const put = (ts, vs, k) => ts.forEach((t, i) => {
      const key = Math.round((t - t0) * 1000) / 1000;
      if (!rows.has(key)) rows.set(key, [null, null, null]);
      rows.get(key)[k] = typeof vs[i] === 'number' ? vs[i] * CM_PER_M : vs[i];
    });
    put(answer.t, answer.speed, 0);
    if (answer.planned) put(answer.planned.t, answer.planned.speed, 1);
    if (answer.fit) put(answer.fit.t, answer.fit.speed, 2);
    const keys = [...rows.keys()].sort((a, b) => a - b);
    const data = [keys, ...[0, 1, 2].map((k) => keys.map((x) => rows.get(x)[k]))];
    const container = $('#review-speed');
    const width = Math.max(240, container.clientWidth || 400);
    if (this.plot) this.plot.destroy();
    const axis = { stroke: '#52606d', grid: { stroke: '#e6ebf0' }, ticks: { stroke: '#d9e2ec' } };
    const fmt = (u, v) => (v == null ? '—' : `${v.toFixed(1)} cm/s`);
    this.plot = new uPlot({
      width, height: 200,
      cursor: { drag: { x: false, y: false } },
      scales: { x: { time: false }, y: { range: (u, lo, hi) => [0, Math.max(10, (hi ?? 0) * 1.15)] } },
      axes: [{ ...axis, label: 'time in the trial (s)', labelSize: 16, size: 32 }, { ...axis, label: 'cm/s', labelSize: 16, size: 44, values: (u, v) => v.map((x) => x.toFixed(0)) }],
      series: [{ label: 't (s)', value: (u, v) => (v == null ? '—' : v.toFixed(2)) },
        { label: 'Hand', stroke: COLORS.hand, width: 2, spanGaps: true, value: fmt, points: { show: false } },
        { label: 'Planned', stroke: COLORS.planned, width: 1.5, dash: [6, 4], spanGaps: true, value: fmt, points: { show: false } },
        { label: 'Min-jerk fit', stroke: COLORS.fit, width: 2, spanGaps: true, value: fmt, points: { show: false } }],
    }, data, container);
  }
}
