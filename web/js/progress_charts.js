// A patient's progress by date: one small uPlot chart per key metric the robot measures
// (GET /api/patients/{id}/progress: each session's median over its movements, by mode), and
// one per clinical scale with scores (GET /api/patients/{id}/scores). Every chart has the same
// date axis, so a change in a scale can be read against the robot's measures of the same weeks.
// Active, active-assisted and passive reaches are separate lines; a session that ended early
// (aborted, interrupted) is a hollow red point, not joined into its line; the healthy
// reference (simulated patients) is a shaded band. Each metric keeps a y range of its own
// with a minimum span, so session-to-session noise does not look like a cliff.
import uPlot from '/vendor/uPlot.esm.js';
import { el, fmtDay, fmtDayTime, parseDay, monthName, CM_PER_M } from './dom.js';

// The robot's metrics, in order, with how to read them (docs/api.md "Sessions" and "bead
// analyze") and the y range each keeps: floor/ceil bound it, minSpan is the least it shows,
// fixed is a range it always has.
const CHARTS = [
  { key: 'movement_time_s', label: 'Movement time', unit: 's', better: 'lower is faster', floor: 0, minSpan: 1 },
  { key: 'peak_speed_m_per_s', label: 'Peak speed', unit: 'cm/s', scale: CM_PER_M, better: 'higher is faster', floor: 0, minSpan: 10 },
  { key: 'sparc', label: 'Smoothness (SPARC)', unit: '', better: 'closer to 0 is smoother', ceil: 0, minSpan: 1 },
  { key: 'ldlj', label: 'Log dimensionless jerk', unit: '', better: 'closer to 0 is smoother', ceil: 0, minSpan: 2 },
  { key: 'path_length_ratio', label: 'Path length ratio', unit: '', better: '1 is a straight path', floor: 1, minSpan: 0.2 },
  { key: 'endpoint_error_m', label: 'Missed the target by', unit: 'cm', scale: CM_PER_M, better: 'lower is more accurate', floor: 0, minSpan: 1 },
  { key: 'min_jerk_fit.residual_area_m2', label: 'Fit to a smooth reach', unit: 'cm²', scale: 1e4, better: 'below 50 cm² is one smooth movement', floor: 0, minSpan: 50 },
  { key: 'assistance_ratio', label: 'Robot share of the work', unit: '%', scale: 100, better: 'lower is more independent', fixed: [0, 100] },
  { key: 'assistance', label: 'Assistance set', unit: '%', scale: 100, better: 'lower is less help from the robot', fixed: [0, 100] },
  { key: 'reaction_time_s', label: 'Reaction time', unit: 's', better: 'lower is quicker', floor: 0, minSpan: 0.5 },
  { key: 'choice_correct', label: 'Fork choices right', unit: '%', scale: 100, better: 'higher is better', fixed: [0, 100] },
];

// The modes as separate series, in this order (the progress answer's "modes" keys).
const MODES = ['active', 'active_assisted', 'passive'];
const MODE_STYLE = {
  active: { stroke: '#0b6e79', dash: null },
  active_assisted: { stroke: '#c05621', dash: null },
  passive: { stroke: '#7b8794', dash: [5, 4] },
  all: { stroke: '#0b6e79', dash: null },
};
const EARLY_COLOR = '#c81e1e';
const BAND_FILL = 'rgba(47, 122, 79, 0.15)';
const BAND_TEXT = '#2f6b47';
// The parts of a scale (muscle groups, hands): colours apart from the modes' teal, orange and grey.
const PART_COLORS = ['#1e4f8a', '#7c3aed', '#2f7a4f', '#be185d', '#475569', '#a16207'];
const DAY_S = 86_400;
const AXIS = { stroke: '#52606d', grid: { stroke: '#e6ebf0' }, ticks: { stroke: '#d9e2ec' } };
const FALLBACK_MODE_LABELS = { active: 'Active', active_assisted: 'Active-assisted', passive: 'Passive', all: 'All reaches' };

export class ProgressCharts {
  /**
   * nodes: {robot, scores, legend, note, scoresHeading}: the containers of the robot's charts
   * and the scales' charts, the shared legend, the note under the charts, the scales' heading.
   */
  constructor(nodes) {
    this.nodes = nodes;
    this.plots = [];
    this.progress = null;
    this.scores = null;
    this.modeLabel = (m) => FALLBACK_MODE_LABELS[m] || m;
    this.counts = { robot: 0, scores: 0 };
    // Drawn again at the new width when the page's width changes (a window resized, a scroll
    // bar that came with the charts themselves).
    this.drawnWidth = 0;
    let timer = null;
    new ResizeObserver(() => {
      const w = this.nodes.robot.clientWidth;
      if (!w || Math.abs(w - this.drawnWidth) < 2 || !(this.progress || this.scores)) return;
      clearTimeout(timer);
      timer = setTimeout(() => this.draw(), 120);
    }).observe(this.nodes.robot);
  }

  /** modeLabel(mode): the plan schema's label of a mode ("Active-assisted"). */
  setModeLabel(modeLabel) {
    this.modeLabel = (m) => (m === 'all' ? FALLBACK_MODE_LABELS.all : modeLabel(m));
    if (this.progress || this.scores) this.draw();
  }

  clear() {
    this.progress = null;
    this.scores = null;
    this.destroyPlots();
    for (const n of [this.nodes.robot, this.nodes.scores, this.nodes.legend]) n.replaceChildren();
    this.nodes.legend.hidden = true;
    this.nodes.note.hidden = true;
    this.nodes.scoresHeading.hidden = true;
    this.counts = { robot: 0, scores: 0 };
  }

  destroyPlots() {
    for (const p of this.plots) p.destroy();
    this.plots = [];
  }

  /** progress: the API's answer. Returns the number of the robot's charts drawn. */
  showProgress(progress) {
    this.progress = progress || { sessions: [] };
    this.draw();
    return this.counts.robot;
  }

  /** answer: GET /api/patients/{id}/scores. Returns the number of the scales' charts drawn. */
  showScores(answer) {
    this.scores = answer || { scales: [], scores: [] };
    this.draw();
    return this.counts.scores;
  }

  /** Both kinds of chart, on one date axis. */
  draw() {
    this.destroyPlots();
    this.drawnWidth = this.nodes.robot.clientWidth;
    const sessions = (this.progress?.sessions || [])
      .filter((s) => s.medians && Object.keys(s.medians).length)
      .map((s) => ({ ...s, x: Date.parse(s.date || s.created_at) / 1000 }))
      .filter((s) => Number.isFinite(s.x))
      .sort((a, b) => a.x - b.x);
    const scores = (this.scores?.scores || []).map((c) => ({ ...c, x: dayX(c.assessed_on) })).filter((c) => c.x !== null);
    const xs = [...sessions.map((s) => s.x), ...scores.map((c) => c.x)];
    const range = xs.length ? dateRange(Math.min(...xs), Math.max(...xs)) : null;
    const legend = { modes: new Set(), early: false, band: false, parts: false };
    this.counts.scores = this.drawScores(scores, range);
    this.counts.robot = this.drawRobot(sessions, range, legend);
    this.drawLegend(legend);
  }

  drawRobot(sessions, range, legend) {
    const box = this.nodes.robot;
    box.replaceChildren();
    const note = this.nodes.note;
    note.hidden = true;
    if (!sessions.length) {
      if (this.progress) box.append(el('p', { class: 'muted small' }, 'Progress charts appear once a session has analysed movements.'));
      return 0;
    }
    const x = sessions.map((s) => s.x);
    const withModes = sessions.some((s) => s.modes && Object.keys(s.modes).length);
    const reference = this.progress?.reference || null;
    let drawn = 0;
    for (const c of CHARTS) {
      const scale = c.scale || 1;
      const value = (medians) => (typeof medians?.[c.key] === 'number' ? medians[c.key] * scale : null);
      const modes = withModes ? MODES.filter((m) => sessions.some((s) => value(s.modes?.[m]?.medians) !== null)) : ['all'];
      const valueOf = (s, m) => value(m === 'all' ? s.medians : s.modes?.[m]?.medians);
      if (!modes.length || sessions.every((s) => modes.every((m) => valueOf(s, m) === null))) continue;
      const band = reference?.metrics?.[c.key];
      const bandLo = typeof band?.low === 'number' ? band.low * scale : null;
      const bandHi = typeof band?.high === 'number' ? band.high * scale : null;
      const hasBand = bandLo !== null && bandHi !== null;
      const lines = modes.map((m) => sessions.map((s) => (s.ended_early ? null : valueOf(s, m))));
      const early = modes.map((m) => sessions.map((s) => (s.ended_early ? valueOf(s, m) : null)));
      const anyEarly = early.some((ys) => ys.some((v) => v !== null));
      const all = [...lines.flat(), ...early.flat()].filter((v) => v !== null);
      if (hasBand) all.push(bandLo, bandHi);
      const yRange = valueRange(all, c);

      const fig = el('figure', {
        class: 'progress-chart',
        dataset: { testid: 'progress-chart', metric: c.key, series: modes.join(' '), reference: hasBand ? 'band' : 'none', endedEarly: String(sessions.filter((s) => s.ended_early).length) },
      },
      el('figcaption', {}, el('strong', {}, c.label), c.unit ? ` (${c.unit})` : '', el('span', { class: 'muted small' }, ` — ${c.better}`)));
      fig.dataset.xRange = range.map((v) => Math.round(v)).join(' ');
      box.append(fig);
      const readout = el('p', { class: 'chart-readout muted small', dataset: { testid: 'chart-readout' } });
      const latest = () => {
        for (let i = sessions.length - 1; i >= 0; i--) {
          const parts = modes.map((m) => [m, valueOf(sessions[i], m)]).filter(([, v]) => v !== null);
          if (parts.length) return this.readoutText(sessions[i], parts, c, i === sessions.length - 1 ? 'Last session' : 'Last measured');
        }
        return '';
      };
      readout.textContent = latest();

      const series = [{}];
      modes.forEach((m) => {
        const st = MODE_STYLE[m];
        series.push({ label: this.modeLabel(m), stroke: st.stroke, width: 2, dash: st.dash || undefined, spanGaps: true,
          points: { show: true, size: 6, fill: st.stroke, stroke: st.stroke } });
      });
      modes.forEach((m) => {
        series.push({ label: `${this.modeLabel(m)}, ended early`, stroke: EARLY_COLOR, width: 0, paths: () => null,
          points: { show: true, size: 9, width: 2, stroke: EARLY_COLOR, fill: '#ffffff' } });
      });
      const plot = new uPlot({
        width: chartWidth(fig), height: 170,
        legend: { show: false },
        cursor: { drag: { x: false, y: false }, points: { show: false } },
        scales: { x: { time: true, range: () => range }, y: { range: () => yRange } },
        axes: [timeAxis(range), { ...AXIS, size: 50, space: 24, values: (u, vals) => vals.map((v) => fmtTick(v)) }],
        series,
        hooks: {
          drawClear: hasBand ? [(u) => drawBand(u, bandLo, bandHi)] : [],
          draw: hasBand ? [(u) => drawBandLabel(u, bandLo, bandHi, shortLabel(reference.label))] : [],
          setCursor: [(u) => {
            const i = u.cursor.idx;
            if (i === null || i === undefined) { readout.textContent = latest(); return; }
            const parts = modes.map((m) => [m, valueOf(sessions[i], m)]).filter(([, v]) => v !== null);
            readout.textContent = parts.length ? this.readoutText(sessions[i], parts, c, null) : latest();
          }],
        },
      }, [x, ...lines, ...early], fig);
      this.plots.push(plot);
      if (hasBand) {
        fig.append(el('p', { class: 'chart-ref small', dataset: { testid: 'chart-reference' } },
          el('span', { class: 'sw sw-band', 'aria-hidden': 'true' }),
          ` ${shortLabel(reference.label)}: ${fmtSpan(bandLo, bandHi)}${c.unit ? ` ${c.unit}` : ''}`));
        legend.band = true;
      }
      fig.append(readout);
      modes.forEach((m, i) => { if (lines[i].some((v) => v !== null)) legend.modes.add(m); });
      if (anyEarly) legend.early = true;
      drawn++;
    }
    if (drawn) {
      const lines = [];
      if (legend.modes.has('passive')) {
        lines.push('Passive reaches show the robot moving the arm, not the patient\u2019s own control: read the active and active-assisted lines for the patient\u2019s progress.');
      }
      if (legend.band) lines.push(referenceText(reference, this.modeLabel));
      if (legend.early) lines.push('A hollow red point is a session that ended early (aborted by E-STOP, or interrupted): its few movements are not joined into the line.');
      note.replaceChildren(...lines.map((t) => el('span', { class: 'note-line' }, t)));
      note.hidden = !lines.length;
    }
    return drawn;
  }

  readoutText(s, parts, c, prefix) {
    const unit = c.unit ? ` ${c.unit}` : '';
    return `${prefix ? `${prefix}: ` : ''}session #${s.session_id}, ${fmtDayTime(s.date || s.created_at)}`
      + `${s.ended_early ? ' (ended early)' : ''} — `
      + parts.map(([m, v]) => `${this.modeLabel(m)} ${fmtTick(v)}${unit}`).join(', ');
  }

  drawScores(scores, range) {
    const box = this.nodes.scores;
    box.replaceChildren();
    const scales = this.scores?.scales || [];
    let drawn = 0;
    for (const scale of scales) {
      const mine = scores.filter((c) => c.scale === scale.id);
      if (!mine.length) continue;
      const parts = scale.parts?.length
        ? scale.parts.filter((p) => mine.some((c) => c.part === p.id)) : [{ id: null, label: scale.abbreviation }];
      // One value per part and day: the one recorded last.
      const days = [...new Set(mine.map((c) => c.x))].sort((a, b) => a - b);
      const ys = parts.map((p) => days.map((d) => {
        const same = mine.filter((c) => c.x === d && (p.id === null || c.part === p.id));
        if (!same.length) return null;
        same.sort((a, b) => String(a.created_at).localeCompare(String(b.created_at)) || a.id - b.id);
        return same[same.length - 1].score;
      }));
      // A graded (ordinal) scale is drawn by its grades' order, evenly spaced: 0, 1, 1+, 2, 3, 4.
      const graded = scale.grades?.length ? scale.grades : null;
      const gradeIndex = (v) => graded.findIndex((g) => Math.abs(g.value - v) < 1e-9);
      if (graded) ys.forEach((row) => row.forEach((v, i) => { if (v !== null) row[i] = gradeIndex(v); }));
      const observed = ys.flat().filter((v) => v !== null);
      let lo = scale.minimum;
      let hi = scale.maximum;
      if (graded) { lo = -0.3; hi = graded.length - 0.7; }
      if (!graded && hi - lo > 100) hi = Math.min(hi, Math.max(lo + 50, Math.ceil((Math.max(...observed) * 1.25) / 10) * 10));
      const fig = el('figure', {
        class: 'progress-chart score-chart',
        dataset: { testid: 'score-chart', scale: scale.id, series: parts.map((p) => p.id || scale.id).join(' ') },
      },
      el('figcaption', {}, el('strong', {}, scale.abbreviation), ` ${scale.label}`, el('span', { class: 'muted small' }, ` — ${scale.better}`)));
      fig.dataset.xRange = range.map((v) => Math.round(v)).join(' ');
      box.append(fig);
      const series = [{}, ...parts.map((p, i) => ({
        label: p.label, stroke: PART_COLORS[i % PART_COLORS.length], width: 2, spanGaps: true,
        points: { show: true, size: 6, fill: PART_COLORS[i % PART_COLORS.length] },
      }))];
      const yAxis = graded
        ? { ...AXIS, size: 36, splits: () => graded.map((g, i) => i), values: (u, vals) => vals.map((v) => graded[v]?.name ?? '') }
        : { ...AXIS, size: 44, space: 22, values: (u, vals) => vals.map((v) => fmtTick(v)) };
      const plot = new uPlot({
        width: chartWidth(fig), height: 170,
        legend: { show: false },
        cursor: { drag: { x: false, y: false }, points: { show: false } },
        scales: { x: { time: true, range: () => range }, y: { range: () => [lo, hi] } },
        axes: [timeAxis(range), yAxis],
        series,
      }, [days, ...ys], fig);
      this.plots.push(plot);
      if (scale.parts?.length) {
        fig.append(el('ul', { class: 'legend chart-legend', 'aria-label': `${scale.abbreviation}: ${scale.part_label || 'parts'}` },
          parts.map((p, i) => {
            const sw = el('span', { class: 'sw sw-line', 'aria-hidden': 'true' });
            sw.style.borderTopColor = PART_COLORS[i % PART_COLORS.length];
            return el('li', { dataset: { part: p.id } }, sw, p.label);
          })));
      }
      const last = [...mine].sort((a, b) => a.x - b.x || String(a.created_at).localeCompare(String(b.created_at))).at(-1);
      fig.append(el('p', { class: 'chart-readout muted small' }, `Last: ${fmtDay(last.assessed_on)}, `
        + `${last.part ? `${scale.parts?.find((p) => p.id === last.part)?.label || last.part} ` : ''}${scoreText(last, scale)}`));
      drawn++;
    }
    this.nodes.scoresHeading.hidden = drawn === 0;
    return drawn;
  }

  drawLegend(legend) {
    const items = [];
    for (const m of MODES.concat(['all'])) {
      if (!legend.modes.has(m)) continue;
      const sw = el('span', { class: `sw sw-line${MODE_STYLE[m].dash ? ' sw-dashed' : ''}`, 'aria-hidden': 'true' });
      sw.style.borderTopColor = MODE_STYLE[m].stroke;
      items.push(el('li', { dataset: { series: m, testid: 'legend-item' } }, sw, `${this.modeLabel(m)} reaches`));
    }
    if (legend.early) {
      items.push(el('li', { dataset: { series: 'ended_early', testid: 'legend-item' } },
        el('span', { class: 'sw sw-early', 'aria-hidden': 'true' }), 'Session ended early (aborted or interrupted)'));
    }
    if (legend.band) {
      const ref = this.progress?.reference;
      items.push(el('li', { dataset: { series: 'reference', testid: 'legend-item' } },
        el('span', { class: 'sw sw-band', 'aria-hidden': 'true' }), `${shortLabel(ref?.label)}, reaching on their own (shaded band)`));
    }
    this.nodes.legend.replaceChildren(...items);
    this.nodes.legend.hidden = !items.length;
  }
}

/** "45 / 66", "32 / 150 blocks", or a graded scale's grade ("1+"). */
export function scoreText(score, scale) {
  if (scale?.grades?.length) return score.grade ?? scale.grades.find((g) => Math.abs(g.value - score.score) < 1e-9)?.name ?? String(score.score);
  const unit = scale?.unit && scale.unit !== 'points' ? ` ${scale.unit}` : '';
  return `${fmtTick(score.score)} / ${scale ? scale.maximum : '?'}${unit}`;
}

/** The reference's label without its explanation in brackets: "Healthy simulated patients". */
export function shortLabel(label) {
  const text = String(label || 'Reference');
  const cut = text.indexOf(' (');
  return cut > 0 ? text.slice(0, cut) : text;
}

function referenceText(ref, modeLabel) {
  if (!ref) return '';
  const who = typeof ref.patients === 'number' ? ` (${ref.patients} simulated healthy arms)` : '';
  return `The shaded band: ${ref.label || 'the reference'}. They reached on their own, as in `
    + `${modeLabel(ref.mode || 'active').toLowerCase()} mode${who}: compare the band with the active line. `
    + 'They are simulated by the server, not measured people.';
}

/** A calendar date as uPlot's x (seconds), at local noon. */
function dayX(text) {
  const d = parseDay(text);
  return d ? d.getTime() / 1000 : null;
}

/** The shared date range: a little beyond the first and last date, at least an hour wide. */
function dateRange(lo, hi) {
  const pad = Math.max((hi - lo) * 0.06, 1800);
  return [lo - pad, hi + pad];
}

/** The date axis: days ("14 Mar") over days and more; times of day when the range is within a day. */
function timeAxis(range) {
  const [a, b] = range;
  const first = new Date(a * 1000);
  const last = new Date(b * 1000);
  const oneDay = first.toDateString() === last.toDateString() || b - a < DAY_S;
  const oneYear = first.getFullYear() === last.getFullYear();
  const pad2 = (n) => String(n).padStart(2, '0');
  return {
    ...AXIS, size: 42, space: 64,
    label: oneDay ? fmtDay(new Date(((a + b) / 2) * 1000)) : (oneYear ? String(first.getFullYear()) : 'date'),
    labelSize: 14, labelFont: '12px system-ui, sans-serif',
    values: (u, splits, axisIdx, space, incr) => splits.map((v) => {
      const d = new Date(v * 1000);
      if (incr < DAY_S) return `${pad2(d.getHours())}:${pad2(d.getMinutes())}`;
      if (incr >= 28 * DAY_S) return `${monthName(d.getMonth())}${oneYear ? '' : ` ${d.getFullYear()}`}`;
      return `${d.getDate()} ${monthName(d.getMonth())}${oneYear ? '' : ` ${String(d.getFullYear()).slice(2)}`}`;
    }),
  };
}

/**
 * The y range of a metric: its values and reference band with a little room, at least its
 * minimum span, from its floor (a length or a time from 0), never above its ceiling (SPARC and
 * LDLJ are below 0).
 */
export function valueRange(values, c) {
  if (c.fixed) return c.fixed;
  let lo = values.length ? Math.min(...values) : 0;
  let hi = values.length ? Math.max(...values) : 0;
  const pad = (hi - lo) * 0.12;
  lo -= pad; hi += pad;
  const span = c.minSpan || 1;
  if (hi - lo < span) {
    const mid = (hi + lo) / 2;
    lo = mid - span / 2; hi = mid + span / 2;
  }
  // A measure that cannot go below its floor (0 s, 0 cm; a path ratio of 1) is drawn from it.
  if (c.floor !== undefined) { lo = c.floor; hi = Math.max(hi, c.floor + span); }
  if (c.ceil !== undefined && hi > c.ceil) { lo -= hi - c.ceil; hi = c.ceil; }
  return [lo, hi];
}

function chartWidth(fig) {
  const w = fig.clientWidth - 16;
  return Math.max(220, Number.isFinite(w) && w > 0 ? w : 320);
}

/** The band's top and height on the canvas (device pixels), at least 2 px high. */
function bandBox(u, lo, hi) {
  const { bbox } = u;
  const clamp = (y) => Math.max(bbox.top, Math.min(bbox.top + bbox.height, y));
  const top = clamp(u.valToPos(hi, 'y', true));
  return { top, height: Math.max(2, clamp(u.valToPos(lo, 'y', true)) - top) };
}

/** The reference band, behind the grid and the lines. */
function drawBand(u, lo, hi) {
  const { top, height } = bandBox(u, lo, hi);
  u.ctx.save();
  u.ctx.fillStyle = BAND_FILL;
  u.ctx.fillRect(u.bbox.left, top, u.bbox.width, height);
  u.ctx.restore();
}

/** The band's label inside it, over the grid, when the band is tall enough to hold it. */
function drawBandLabel(u, lo, hi, label) {
  const { top, height } = bandBox(u, lo, hi);
  const px = Math.round(10 * devicePixelRatio);
  if (!label || height < px * 1.3) return;
  const { ctx } = u;
  ctx.save();
  ctx.font = `${px}px system-ui, sans-serif`;
  ctx.textBaseline = 'top';
  ctx.textAlign = 'left';
  const x = u.bbox.left + 4 * devicePixelRatio;
  const y = top + 2 * devicePixelRatio;
  ctx.fillStyle = 'rgba(255, 255, 255, 0.75)';
  ctx.fillRect(x - 2 * devicePixelRatio, y - devicePixelRatio, ctx.measureText(label).width + 4 * devicePixelRatio, px + 2 * devicePixelRatio);
  ctx.fillStyle = BAND_TEXT;
  ctx.fillText(label, x, y);
  ctx.restore();
}

/** "1.22–1.25", or one figure when both read the same. */
function fmtSpan(lo, hi) {
  const a = fmtTick(lo);
  const b = fmtTick(hi);
  return a === b ? a : `${a}–${b}`;
}

function fmtTick(v) {
  const a = Math.abs(v);
  if (a !== 0 && (a < 0.01 || a >= 1e4)) return v.toExponential(1);
  return String(Number(v.toFixed(a < 1 ? 3 : a < 10 ? 2 : 1)));
}
