// The patient's reach on their page (GET /api/patients/{id}/calibrations, docs/api.md "Reach
// calibration"): the newest calibration drawn in the top and side views (its points and the
// outline of the fitted reach), its figures in cm, and every earlier one in a table.
import { api } from './api.js';
import { $, el } from './dom.js';
import { WorkspaceViews } from './workspace_views.js';
import { reachSummary } from './reach_outline.js';

const cm = (m) => `${Math.round(m * 100)} cm`;

export class ReachView {
  /** onCalibrate(patientId): start a calibration session for the patient. */
  constructor(hooks, onCalibrate) {
    this.hooks = hooks;
    this.views = new WorkspaceViews($('#reach-top'), $('#reach-side'));
    this.patientId = null;
    this.latest = null;
    $('#calibrate-reach').addEventListener('click', () => this.patientId && onCalibrate(this.patientId));
  }

  reset(patientId) {
    this.patientId = patientId;
    this.latest = null;
    $('#reach-views').hidden = true;
    $('#reach-history').hidden = true;
    $('#reach-history-body').replaceChildren();
    $('#reach-summary').textContent = patientId === null ? '' : 'Loading the reach calibrations…';
  }

  async load(patientId) {
    this.patientId = patientId;
    let answer;
    try {
      answer = await api.calibrations(patientId);
    } catch (err) {
      $('#reach-summary').textContent = `Could not load the reach calibrations: ${err.message}`;
      return;
    }
    if (patientId !== this.patientId) return;
    const list = answer.calibrations || [];
    this.latest = answer.latest;
    this.hooks.calibrations = list.length;
    const summary = $('#reach-summary');
    if (!this.latest) {
      summary.textContent = 'No reach calibration yet: calibrate it before using exercises from the library, which are set as a share of the patient\u2019s reach.';
      return;
    }
    const c = this.latest;
    summary.textContent = `Calibrated ${c.created_at.slice(0, 10)}${c.recorded_by_username ? ` by ${c.recorded_by_username}` : ''}: `
      + `${reachSummary(c.workspace.reach_m)} from the centre of their reach (${c.point_count} points).`;
    $('#reach-views').hidden = false;
    this.draw();
    $('#reach-history-body').replaceChildren(...[...list].reverse().map((x) => {
      const r = x.workspace.reach_m;
      return el('tr', { dataset: { testid: 'reach-row' } },
        el('td', {}, x.created_at.slice(0, 16).replace('T', ' ')), el('td', {}, x.recorded_by_username || '—'),
        ...['forward', 'back', 'left', 'right', 'up', 'down'].map((k) => el('td', { class: 'num' }, cm(r[k]))),
        el('td', {}, x.session_id ? el('a', { href: `#/sessions/${x.session_id}` }, `session ${x.session_id}`) : 'points given'));
    }));
    $('#reach-history').hidden = false;
  }

  draw() {
    if (!this.latest || $('#reach-views').hidden) return;
    this.views.draw({ movements: [], reach: this.latest.workspace, reachPoints: this.latest.points });
  }
}
