// The open session: the control bar (state, time, trial, target, force, commands, E-STOP),
// the live views over the WebSocket, the per-trial results and, once it ended, the CSV link.
// Messages only update state; drawing happens once per animation frame.
import { api } from './api.js';
import { $, el, ACTIVE_STATES, TERMINAL_STATES, STATE_LABELS, CM_PER_M, fmtClock, fmtNum, fmtPointCm } from './dom.js';
import { LiveSocket } from './live_socket.js';
import { SpeedPlot, ForcePlot } from './speed_plot.js';
import { WorkspaceViews } from './workspace_views.js';
import { Scene3D, webglAvailable } from './scene3d.js';
import { TrialReview } from './trial_review.js';
import { SessionNotes } from './session_notes.js';
import { serverLink } from './server_link.js';
import { loadPlanFields } from './plan_fields.js';
import { pdfWithProgress } from './pdf_download.js';
import { PatientScreenDialog } from './patient_screen_dialog.js';
import { reachSummary } from './reach_outline.js';
import { LiveAssistanceControl } from './live_assistance_control.js';

const TRAIL_S = 2.0;         // seconds of hand and bead trail
const POLL_MS = 1000;        // REST polling of the session while the socket is down
const COMMANDS = ['start', 'pause', 'resume', 'stop'];
const ENABLED_IN = {
  start: ['created'],
  pause: ['running'],
  resume: ['paused'],
  stop: ['running', 'paused'],
};

export class SessionController {
  /** hooks: the window.__bead test hook object (see web/README.md). */
  constructor(hooks) {
    this.hooks = hooks;
    this.bar = $('#session-bar');
    this.views = new WorkspaceViews($('#top-view'), $('#side-view'));
    this.plot = new SpeedPlot($('#speed-plot'));
    this.forcePlot = new ForcePlot($('#force-plot'));
    this.scene3d = null; // made when first shown (WebGL)
    this.review = new TrialReview(hooks);
    this.notes = new SessionNotes();
    this.assistance = new LiveAssistanceControl();
    this.notes.onSaved = (s) => { if (s && this.session && s.id === this.session.id) this.session.notes = s.notes; };
    this.viewVisible = false;
    this.frames = 0; this.frameWindowStart = performance.now(); this.renderMsMax = 0;
    this.unreachable = false; // no answer from the server: the robot's state is unknown here
    this.fields = null; // the plan schema's labels of kinds and modes, once loaded (logged in)
    this.patientScreen = new PatientScreenDialog({ onEstop: () => this.estop('button') });
    this.reset(null);
    serverLink.onChange((reachable) => this.onServerReachable(reachable));

    for (const c of COMMANDS) $(`#${c}`).addEventListener('click', () => this.command(c));
    const estop = $('#estop');
    // pointerdown reacts before the button is released; click covers keyboard activation.
    estop.addEventListener('pointerdown', (e) => { if (e.button === 0) this.estop('button'); });
    estop.addEventListener('click', () => this.estop('button'));

    $('#continue-plan').addEventListener('click', () => this.continuePlan());
    $('#save-calibration').addEventListener('click', () => this.saveCalibration());
    $('#trials-body').addEventListener('click', (e) => this.openTrialRow(e.target.closest('tr')));
    $('#trials-body').addEventListener('keydown', (e) => { if (e.key === 'Enter') this.openTrialRow(e.target.closest('tr')); });
    const frame = () => {
      const t0 = performance.now();
      this.render();
      this.countFrame(t0, performance.now());
      requestAnimationFrame(frame);
    };
    requestAnimationFrame(frame);
  }

  reset(id) {
    if (this.socket) this.socket.close();
    clearInterval(this.pollTimer);
    clearTimeout(this.closeTimer);
    clearTimeout(this.safetyTimer);
    $('#safety-banner').hidden = true;
    this.id = id;
    this.session = null;
    this.patient = null;
    this.state = null;
    this.tS = null;
    this.hand = null; this.bead = null; this.force = null; this.trialIndex = null; this.lastTrialIndex = null;
    this.handTrail = []; this.beadTrail = []; this.trailT = [];
    this.preview = null; // the plan's sampled movements (POST /api/plans/preview)
    this.reach = null; // the patient's newest calibrated reach (GET /api/patients/{id}/calibrations)
    this.ball = null; this.ballTrial = null; this.ballElapsed = 0; this.ballLastT = null;
    this.everLive = false;
    this.linkLost = false;
    this.clockBase = null; // {active, t}: the session clock (pauses left out) at session time t
    this.scene3d?.clearTrail();
    this.scene3d?.setPlan([]);
    this.scene3d?.setLive({});
    this.review?.hide();
    this.notes?.show(null);
    this.trials = new Map();
    this.events = [];
    this.busy = false;
    this.estopInFlight = false;
    this.finished = false;
    this.socket = null;
    this.patientScreen.setSession(id, null);
    this.dirty = true; this.textDirty = true; this.trialsDirty = true;
    this.plot.reset();
    this.forcePlot.reset();
    Object.assign(this.hooks, {
      sessionId: id, state: null, t_s: null, framesReceived: 0, speedSamples: 0, plotUpdates: 0,
      plotPoints: 0, hand: null, handDraws: 0, trials: 0, socket: 'closed', estopRequests: 0,
      ball: null, connectionLost: false, trailPoints: 0, sceneRenders: this.scene3d?.renders ?? 0,
    });
    this.showConnection();
    this.showError(null);
    $('#exports').hidden = true;
    $('#events-box').hidden = true;
    $('#events-list').replaceChildren();
    this.updateBar();
  }

  isActive() { return ACTIVE_STATES.has(this.state); }

  /** The live link's banner in the session view, and the server's in the session bar. */
  showConnection() {
    const lost = !!this.linkLost && !this.unreachable;
    $('#connection-banner').hidden = !lost;
    $('#server-banner').hidden = !(this.unreachable && this.id);
    document.body.classList.toggle('connection-lost', lost || this.unreachable);
    this.hooks.connectionLost = lost || this.unreachable;
    this.hooks.serverUnreachable = this.unreachable;
  }

  onServerReachable(reachable) {
    this.unreachable = !reachable;
    this.showConnection();
    this.updateBar();
    if (reachable && this.id) this.reload();
  }

  /** The server is back: its state of the open session replaces what the page last knew. */
  async reload() {
    const id = this.id;
    try {
      const s = await api.session(id);
      if (this.id !== id) return;
      this.showError(null);
      this.applySession(s);
      if (!this.preview) this.loadPreview(s);
      this.loadTrials();
      if (!TERMINAL_STATES.has(s.state) && !this.socket) this.connect();
      else if (!TERMINAL_STATES.has(s.state)) this.socket.reconnectNow();
    } catch { /* still failing: the next answer tries again */ }
  }

  /** Opens session `id` (keeps the live state when it is already open). */
  async open(id) {
    id = Number(id);
    if (!this.fields) loadPlanFields(api).then((f) => { this.fields = f; this.textDirty = true; }).catch(() => { /* raw names */ });
    if (this.id !== id) {
      this.reset(id);
      try {
        const s = await api.session(id);
        if (this.id !== id) return;
        this.patient = this.patientLookup ? this.patientLookup(s.patient_id) || null : null;
        this.applySession(s);
        this.loadPreview(s);
        this.loadPatient(s.patient_id);
        this.loadReach(s.patient_id);
        this.loadTrials();
        if (!TERMINAL_STATES.has(s.state)) this.connect();
      } catch (err) {
        if (this.id !== id) return;
        this.showError(err.status === 404 ? `Session ${id} does not exist.` : `Could not load session ${id}: ${err.message}`);
      }
    }
    this.updateBar();
  }

  setViewVisible(visible) {
    this.viewVisible = visible;
    if (!visible) this.patientScreen.hide();
    if (visible && !this.scene3d && webglAvailable()) {
      this.scene3d = new Scene3D($('#live-3d'));
      if (this.preview) this.scene3d.setPlan(this.preview.movements);
    } else if (visible && !this.scene3d && !$('#live-3d').dataset.fallback) {
      $('#live-3d').dataset.fallback = 'no-webgl';
      $('#live-3d').textContent = 'This browser cannot draw 3D (no WebGL); the top and side views show the arm.';
    }
    if (visible && this.review.shown) this.review.draw();
    this.dirty = true;
    this.updateBar();
  }

  async loadPatient(patientId) {
    try {
      const p = await api.patient(patientId);
      if (this.session && this.session.patient_id === patientId) { this.patient = p; this.updateBar(); }
    } catch { /* the bar just shows no name */ }
  }

  /** The patient's newest calibrated reach, drawn behind the top and side views (none: not drawn). */
  async loadReach(patientId) {
    const id = this.id;
    try {
      const { latest } = await api.calibrations(patientId);
      if (this.id !== id) return;
      this.reach = latest?.workspace || null;
      this.dirty = true;
    } catch { /* drawn without it */ }
  }

  /** The plan's movements sampled by the server, for the 3D and 2D paths and an intercept's ball. */
  async loadPreview(s) {
    const id = this.id;
    try {
      const p = await api.previewPlan(s.plan, 50);
      if (this.id !== id) return;
      this.preview = p;
      this.scene3d?.setPlan(p.movements);
      this.dirty = true;
    } catch { /* the views draw straight lines from the session's movements */ }
  }

  async loadTrials() {
    const id = this.id;
    try {
      const trials = await api.trials(id);
      if (this.id !== id) return;
      for (const t of trials) this.trials.set(t.index, t);
      this.trialsDirty = true;
    } catch (err) {
      if (this.id === id) this.showError(`Could not load the trials: ${err.message}`);
    }
  }

  connect() {
    const id = this.id;
    this.socket = new LiveSocket(api.socketUrl(id), {
      onMessage: (m) => { if (this.id === id) this.onMessage(m); },
      onStatus: (st) => {
        if (this.id !== id) return;
        this.hooks.socket = st;
        const node = $('#ws-status');
        node.dataset.status = st;
        node.textContent = { live: 'Live', connecting: 'Connecting…', reconnecting: 'Reconnecting…',
          closed: this.finished ? 'Session ended' : 'Closed' }[st] || st;
        if (st === 'live') this.everLive = true;
        else if (this.everLive && st === 'reconnecting') serverLink.check(); // the server itself gone?
        // Shown prominently: while the session may run, the therapist must know the view is stale.
        this.linkLost = this.everLive && !this.finished && st !== 'live' && !TERMINAL_STATES.has(this.state);
        this.showConnection();
      },
    });
    // While the socket is down, keep the state and time current over REST.
    this.pollTimer = setInterval(async () => {
      if (this.id !== id || this.finished || (this.socket && this.socket.open)) return;
      try { const s = await api.session(id); if (this.id === id) this.applySession(s); } catch { /* next time */ }
    }, POLL_MS);
  }

  onMessage(m) {
    switch (m.type) {
      case 'hello':
        this.applySession(m.session);
        this.loadTrials(); // fills trials that ended while disconnected
        break;
      case 'telemetry':
        this.onTelemetry(m);
        break;
      case 'state':
        if (typeof m.t_s === 'number') this.tS = m.t_s;
        if (typeof m.active_s === 'number') this.clockBase = { active: m.active_s, t: m.t_s };
        this.setState(m.state);
        break;
      case 'trial':
        if (m.trial) {
          this.trials.set(m.trial.index, m.trial);
          this.trialsDirty = true; this.textDirty = true;
        }
        break;
      case 'event':
        if (m.event) this.addEvent(m.event);
        break;
      case 'command_result':
        if (!m.ok && m.error) this.showError(`${m.command}: ${m.error.message} (${m.error.code})`);
        break;
      default:
        break;
    }
  }

  onTelemetry(m) {
    const ts = m.t_s || [];
    const n = ts.length;
    if (!n) return;
    this.hooks.framesReceived++;
    const last = this.trailT.length ? this.trailT[this.trailT.length - 1] : -Infinity;
    for (let i = 0; i < n; i++) {
      if (ts[i] <= last) continue; // a replayed sample after a reconnect
      if (m.hand?.[i]) { this.handTrail.push(m.hand[i]); this.hand = m.hand[i]; }
      if (m.bead?.[i]) { this.beadTrail.push(m.bead[i]); this.bead = m.bead[i]; }
      this.trailT.push(ts[i]);
    }
    const tEnd = ts[n - 1];
    let k = 0;
    while (k < this.trailT.length && this.trailT[k] < tEnd - TRAIL_S) k++;
    if (k) {
      this.trailT.splice(0, k);
      // hand and bead arrays are pushed together in practice; trim each to the time window.
      this.handTrail.splice(0, Math.max(0, this.handTrail.length - this.trailT.length));
      this.beadTrail.splice(0, Math.max(0, this.beadTrail.length - this.trailT.length));
    }
    if (m.force_n?.[n - 1]) this.force = m.force_n[n - 1];
    if (m.trial_index) {
      const was = this.trialIndex;
      this.trialIndex = m.trial_index[n - 1];
      if (this.trialIndex !== was && this.trialIndex >= 0) this.scene3d?.clearTrail(); // the path so far: of this movement
      for (const k of m.trial_index) if (k >= 0 && k > (this.lastTrialIndex ?? -1)) this.lastTrialIndex = k;
    }
    if (tEnd > (this.tS ?? -Infinity)) this.tS = tEnd;
    this.plot.push(ts, m.speed_m_per_s, m.bead);
    this.forcePlot.push(ts, m.force_n);
    if (this.scene3d && m.hand && this.trialIndex >= 0) this.scene3d.addTrail(m.hand);
    this.advanceBall(ts);
    this.dirty = true; this.textDirty = true;
  }

  /**
   * An intercept's ball, from its planned flight (the preview's ball samples, from the launch at
   * the trial's start): its clock runs while the session runs and stands still while paused, as
   * the simulated ball does. Hidden between trials and after the trial ends.
   */
  advanceBall(ts) {
    const mv = this.preview?.movements?.[this.trialIndex];
    if (!mv?.ball?.position?.length || this.trialIndex < 0 || TERMINAL_STATES.has(this.state)) {
      this.ball = null; this.ballTrial = null;
      return;
    }
    const tEnd = ts[ts.length - 1];
    if (this.ballTrial !== this.trialIndex) {
      this.ballTrial = this.trialIndex; this.ballElapsed = 0; this.ballLastT = ts[0];
    }
    if (this.state === 'running') this.ballElapsed += Math.max(0, tEnd - this.ballLastT);
    this.ballLastT = tEnd;
    const { t, position } = mv.ball;
    let k = 0;
    while (k + 1 < t.length && t[k + 1] <= this.ballElapsed) k++;
    if (this.ballElapsed > t[t.length - 1]) { this.ball = null; return; }
    const k1 = Math.min(k + 1, t.length - 1);
    const f = t[k1] > t[k] ? (this.ballElapsed - t[k]) / (t[k1] - t[k]) : 0;
    this.ball = position[k].map((v, j) => v + f * (position[k1][j] - v));
  }

  applySession(s) {
    if (!s || s.id !== this.id) return;
    this.session = { ...(this.session || {}), ...s };
    this.notes.show(this.session);
    if (typeof s.t_s === 'number' && (this.tS === null || s.t_s >= this.tS || TERMINAL_STATES.has(s.state))) this.tS = s.t_s;
    if (typeof s.active_s === 'number') this.clockBase = { active: s.active_s, t: s.t_s };
    this.setState(s.state);
    this.dirty = true; this.textDirty = true;
  }

  setState(state) {
    if (!state) return;
    if (TERMINAL_STATES.has(state)) { this.ball = null; this.dirty = true; }
    const was = this.state;
    this.state = state;
    if (this.session) this.session.state = state;
    this.hooks.state = state;
    this.patientScreen.setSession(this.id, state);
    this.textDirty = true;
    this.updateBar();
    if (TERMINAL_STATES.has(state) && !this.finished) this.finish();
    if (was !== state) this.onStateChange?.(this.id, state);
  }

  async finish() {
    this.finished = true;
    clearInterval(this.pollTimer);
    const id = this.id;
    // Let the last trial frames arrive, then close the socket; the REST answers are authoritative.
    this.closeTimer = setTimeout(() => { if (this.id === id && this.socket) { this.socket.close(); } }, 1500);
    const links = {
      '#telemetry-csv': [api.telemetryCsvUrl(id), `session-${id}-telemetry.csv`],
      '#trials-csv': [api.exportUrl(id, 'csv', 'trials'), `session-${id}-trials.csv`],
      '#export-json': [api.exportUrl(id, 'json'), `session-${id}.json`],
      '#report-html': [api.reportUrl('sessions', id), null],
      '#report-pdf': [api.reportUrl('sessions', id, 'pdf'), `session-${id}-report.pdf`],
    };
    for (const [sel, [href, file]] of Object.entries(links)) {
      const a = $(sel);
      a.href = href;
      if (file) a.setAttribute('download', file);
    }
    pdfWithProgress($('#report-pdf'), $('#report-pdf-status'));
    $('#exports').hidden = false;
    await this.refreshAfterEnd(id);
    setTimeout(() => this.refreshAfterEnd(id), 1500); // trials written just after the end
  }

  async refreshAfterEnd(id) {
    if (this.id !== id) return;
    try {
      const [s, trials] = await Promise.all([api.session(id), api.trials(id)]);
      if (this.id !== id) return;
      this.session = { ...(this.session || {}), ...s };
      if (typeof s.t_s === 'number') this.tS = s.t_s;
      // Merge: the stored trials lag the live trial frames by the DB writer's batch.
      for (const t of trials) this.trials.set(t.index, t);
      this.trialsDirty = true; this.textDirty = true; this.dirty = true;
    } catch (err) {
      if (this.id === id) this.showError(`Could not load the results: ${err.message}`);
    }
  }

  addEvent(ev) {
    this.events.push(ev);
    if (ev.kind === 'assistance_changed') this.assistance.applied(ev);
    if (ev.kind === 'stiffness_changed') this.assistance.appliedStiffness(ev);
    if (ev.kind === 'assistance_changed' || ev.kind === 'stiffness_changed') {
      const label = ev.kind === 'assistance_changed' ? `assistance ${Math.round(ev.value * 100)} %` : `stiffness ${Math.round(ev.value)} N/m`;
      this.plot.mark(ev.t_s, label);
      this.forcePlot.mark(ev.t_s, label);
      this.hooks.plotMarks = (this.hooks.plotMarks || 0) + 1;
    }
    if (ev.kind && ev.kind !== 'state_changed' && !NOT_SAFETY.has(ev.kind)) this.flashSafetyEvent(ev);
    $('#events-box').hidden = false;
    // A state change's value is the session clock; the others' are shown as in the bar's flash.
    const value = ev.kind === 'state_changed' || NOT_SAFETY.has(ev.kind) || typeof ev.value !== 'number' || ev.value === 0 ? ''
      : ` (${fmtNum(ev.value * (SAFETY_SCALE[ev.kind] ?? 1), 1)}${SAFETY_UNITS[ev.kind] || ''})`;
    const what = ev.kind === 'state_changed' ? `Session ${(STATE_LABELS[ev.state] || ev.state || '').toLowerCase()}`
      : ev.kind === 'assistance_changed' ? `Assistance set to ${Math.round(ev.value * 100)} %${ev.by ? ` by ${ev.by}` : ''}`
        : ev.kind === 'stiffness_changed' ? `Guidance stiffness set to ${Math.round(ev.value)} N/m${ev.by ? ` by ${ev.by}` : ''}`
        : SAFETY_LABELS[ev.kind] || OTHER_LABELS[ev.kind] || ev.kind || 'event';
    $('#events-list').append(el('li', { dataset: { kind: ev.kind || '' } }, el('span', { class: 'num' }, fmtClock(ev.t_s)), ' ', what, value));
  }

  /** A safety event as it happens, in the session bar for a few seconds (and in the list below). */
  flashSafetyEvent(ev) {
    const n = $('#safety-banner');
    const what = SAFETY_LABELS[ev.kind] || ev.kind;
    const value = typeof ev.value === 'number' ? ` (${fmtNum(ev.value * (SAFETY_SCALE[ev.kind] ?? 1), 1)}${SAFETY_UNITS[ev.kind] || ''})` : '';
    n.textContent = `${fmtClock(ev.t_s)} ${what}${value}`;
    n.hidden = false;
    this.hooks.safetyEvents = (this.hooks.safetyEvents || 0) + 1;
    clearTimeout(this.safetyTimer);
    this.safetyTimer = setTimeout(() => { n.hidden = true; }, 6000);
  }

  async command(name) {
    if (!this.id || this.busy) return;
    const id = this.id;
    this.busy = true; this.updateBar(); this.showError(null);
    try {
      const s = await api.command(id, name);
      if (this.id === id) this.applySession(s);
    } catch (err) {
      if (this.id === id) {
        this.showError(err.status === 409
          ? `${capital(name)} refused: ${err.message}`
          : `${capital(name)} failed: ${err.message}${err.code ? ` (${err.code})` : ''}`);
        try { this.applySession(await api.session(id)); } catch { /* keep what we have */ }
      }
    } finally {
      this.busy = false; this.updateBar();
    }
  }

  /** "Continue plan": a new session from the trial this one ended in, opened (not started). */
  async continuePlan() {
    const id = this.id;
    const button = $('#continue-plan');
    button.disabled = true;
    this.showError(null);
    try {
      const next = await api.post(`/api/sessions/${id}/continue`);
      location.hash = `#/sessions/${next.id}`;
    } catch (err) {
      if (this.id === id) this.showError(`Continue plan failed: ${err.message}`);
    } finally {
      button.disabled = false;
    }
  }

  /** "Save as reach calibration": the patient's reach fitted to what this ended session recorded. */
  async saveCalibration() {
    const id = this.id;
    const s = this.session;
    const button = $('#save-calibration');
    const note = $('#calibrate-note');
    button.disabled = true;
    try {
      const c = await api.addCalibration(s.patient_id, { session_id: id });
      if (this.id !== id) return;
      note.replaceChildren(`Saved as ${this.patient?.display_name || 'the patient'}\u2019s reach: ${reachSummary(c.workspace.reach_m)} from ${c.point_count} points. `,
        el('a', { href: `#/patients/${s.patient_id}`, dataset: { testid: 'calibrate-patient-link' } }, 'See it on the patient\u2019s page'));
      note.classList.remove('bad');
      this.hooks.calibrationSaved = c.id;
    } catch (err) {
      if (this.id !== id) return;
      note.textContent = `Not saved: ${err.message}`;
      note.classList.add('bad');
    } finally {
      button.disabled = false;
    }
  }

  /** Stops the open session (the logout dialog): {ok} once the server says it is no longer active. */
  async stopSession() {
    const id = this.id;
    try {
      const s = await api.command(id, 'stop');
      if (this.id === id) this.applySession(s);
      return { ok: !ACTIVE_STATES.has(s.state), message: '' };
    } catch (err) {
      if (err.status === 409) { // it ended meanwhile
        try { const s = await api.session(id); this.applySession(s); if (!ACTIVE_STATES.has(s.state)) return { ok: true, message: '' }; } catch { /* below */ }
      }
      return { ok: false, message: err.message };
    }
  }

  /** E-STOP over REST (works with the socket down); retried on network errors. */
  async estop(source = 'button') {
    if (!this.id || this.estopInFlight) return;
    if (!this.isActive() && source !== 'button') return;
    const id = this.id;
    this.estopInFlight = true;
    this.hooks.estopRequests++;
    this.showError(null);
    try {
      for (let attempt = 0; attempt < 20; attempt++) {
        try {
          const s = await api.command(id, 'estop');
          if (this.id === id) this.applySession(s);
          return;
        } catch (err) {
          if (err.status === 409) {
            this.showError(`E-STOP refused: ${err.message}`);
            try { this.applySession(await api.session(id)); } catch { /* keep */ }
            return;
          }
          if (err.status === 401 || err.status === 403) {
            // The login has expired: the live link was authorised when it opened and still takes it.
            const sent = this.socket && this.socket.send({ command: 'estop' });
            this.showError(sent ? 'E-STOP sent over the live link (your login has expired: log in again).'
              : `E-STOP failed: ${err.message} (${err.code}). Use the robot\u2019s hardware stop.`);
            return;
          }
          if (err.status) { this.showError(`E-STOP failed: ${err.message} (${err.code})`); return; }
          // no answer: also send it over the live link if there is one, and keep trying
          const sent = this.socket && this.socket.send({ command: 'estop' });
          this.showError(`E-STOP: the server did not answer${sent ? '; sent over the live link as well' : ''}. Retrying…`);
          await new Promise((r) => setTimeout(r, 250));
        }
      }
      this.showError('E-STOP could not reach the server. Use the robot\u2019s hardware stop.');
    } finally {
      this.estopInFlight = false;
      this.updateBar();
    }
  }

  showError(msg) {
    const node = $('#command-error');
    node.textContent = msg || '';
    node.hidden = !msg;
  }

  // ---- rendering -------------------------------------------------------------------------

  /**
   * The movement under way ({movement, moving: true}) or the next one ({movement, moving: false}).
   * Taken from the telemetry's trial_index (-1 between movements): the session clock t_s keeps
   * running while paused, so the planned start_s of later movements no longer match t_s after a
   * pause. Without telemetry (socket down) it falls back to the plan's times.
   */
  currentMovement() {
    const mv = this.session?.movements || [];
    if (!mv.length || TERMINAL_STATES.has(this.state)) return null;
    if (this.trialIndex !== null && this.trialIndex >= 0 && this.trialIndex < mv.length) {
      return { movement: mv[this.trialIndex], moving: true };
    }
    let last = this.lastTrialIndex ?? -1;
    for (const k of this.trials.keys()) last = Math.max(last, k);
    if (this.trialIndex === null && last < 0) {
      const t = this.tS ?? 0; // no telemetry yet: the plan's times
      for (const m of mv) if (t < m.start_s + m.duration_s) return { movement: m, moving: t >= m.start_s };
      return null;
    }
    return last + 1 < mv.length ? { movement: mv[last + 1], moving: false } : null;
  }

  targetNumber(point) {
    let n = 0;
    for (const ex of this.session?.plan?.exercises || []) {
      for (const t of ex.targets || []) {
        n++;
        if (Array.isArray(t) && t.every((v, i) => Math.abs(v - point[i]) < 1e-9)) return n;
      }
    }
    return null;
  }

  updateBar() {
    const showBar = !!this.id && (this.viewVisible || this.isActive());
    this.bar.hidden = !showBar;
    document.body.classList.toggle('has-session-bar', showBar);
    const state = this.state;
    for (const c of COMMANDS) {
      $(`#${c}`).disabled = this.busy || (this.unreachable && !!this.id) || !ENABLED_IN[c].includes(state);
    }
    const estop = $('#estop');
    estop.disabled = !this.isActive();
    estop.classList.toggle('armed', this.isActive());
    const badge = $('#state');
    // Without the server the page cannot know what the robot does: never show the last state.
    const shown = this.unreachable && this.id ? 'unknown' : state;
    badge.dataset.state = shown || 'unknown';
    badge.textContent = shown === 'unknown' ? 'Unknown' : shown ? (STATE_LABELS[shown] || shown) : '—';
    badge.title = shown === 'unknown' ? 'The server cannot be reached: the robot\u2019s state is not known here' : shown || '';
    this.hooks.stateShown = shown || null;
    const title = $('#sb-title');
    title.textContent = this.id ? `Session #${this.id}` : 'Session';
    title.href = this.id ? `#/sessions/${this.id}` : '#/';
    title.classList.toggle('is-link', !this.viewVisible);
    $('#sb-patient').textContent = this.patient ? this.patient.display_name : '';
    this.textDirty = true;
  }

  kindLabel(kind) { return this.fields ? this.fields.kindLabel(kind) : (kind || '').replace(/_/g, ' '); }
  modeLabel(mode) { return this.fields ? this.fields.modeLabel(mode) : (mode || '').replace(/_/g, '-'); }

  /** The session clock: session time less the pauses (it stands still while paused). */
  activeClock() {
    if (this.tS === null) return null;
    const b = this.clockBase;
    if (!b) return this.tS;
    return this.state === 'running' ? b.active + Math.max(0, this.tS - b.t) : b.active;
  }

  renderText() {
    const s = this.session;
    const clock = this.activeClock();
    setText($('#t-s'), clock === null ? '—' : `${fmtClock(clock)}${s?.duration_s ? ` / ${fmtClock(s.duration_s)}` : ''}`);
    const total = s?.trials_total ?? s?.movements?.length ?? 0;
    const current = this.currentMovement();
    const cur = current?.movement;
    const done = Math.max(this.trials.size, s?.trials_completed ?? 0);
    let n;
    if (TERMINAL_STATES.has(this.state)) n = `${done} of ${total} done`;
    else if (this.state === 'created') n = `— of ${total}`;
    else n = `${cur ? cur.index + 1 : done} of ${total}`;
    setText($('#trial-counter'), s ? n : '—');
    let target = '—';
    if (cur) {
      const num = cur.is_return ? null : this.targetNumber(cur.to);
      target = cur.is_return ? `Start ${fmtPointCm(cur.to)}` : `${num ? `Target ${num} ` : ''}${fmtPointCm(cur.to)}`;
    }
    const exCount = s?.plan?.exercises?.length ?? 0;
    setText($('#current-exercise'), cur
      ? `${cur.exercise + 1}/${exCount} ${this.kindLabel(cur.kind)} · ${this.modeLabel(cur.mode)}` : '—');
    setText($('#current-target'), target);
    this.assistance.update(s, this.state, cur);
    $('#current-target').title = target;
    setText($('#current-target-label'), cur && !current.moving ? 'Next target' : 'Current target');
    setText($('#force'), this.force ? `${Math.hypot(...this.force).toFixed(1)} N` : '—');
    const summary = $('#session-summary');
    if (s) {
      const ex = s.plan?.exercises || [];
      const late = s.deadline_misses > 0
        ? ` · the robot\u2019s control ran late ${s.deadline_misses} time${s.deadline_misses === 1 ? '' : 's'} (movements may be less smooth)` : '';
      setText(summary, `${ex.length} exercise${ex.length === 1 ? '' : 's'} (${[...new Set(ex.map((e) => `${this.kindLabel(e.kind)} · ${this.modeLabel(e.mode)}`))].join(', ')}) · `
        + `${total} trials · about ${fmtClock(s.duration_s)} planned`
        + (s.pacing === 'fast' ? ' · simulated faster than real time' : '')
        + (s.plan?.start_at_trial ? ` · continues the plan from its trial ${s.plan.start_at_trial + 1}` : '')
        + late);
    } else setText(summary, '');
    const outcome = $('#session-outcome');
    const at = fmtClock(this.tS);
    const text = {
      completed: `Session completed: all ${total} movements run.`,
      stopped: `Session stopped at ${at}; ${done} of ${total} trials done.`,
      aborted: `Session aborted by E-STOP at ${at}: the robot was disabled. ${done} of ${total} trials done.`,
      interrupted: `Session interrupted at ${at}: the server stopped while it ran. The telemetry up to then is kept.`,
    }[this.state];
    outcome.hidden = !text;
    setText(outcome, text || '');
    outcome.dataset.state = this.state || '';
    // A session stopped part-way goes on as a new session from the trial it ended in.
    const planStart = s?.plan?.start_at_trial ?? 0;
    const doneTrials = s?.trials_completed ?? 0;
    const resumable = TERMINAL_STATES.has(this.state) && this.state !== 'completed' && s && doneTrials < total;
    $('#continue-box').hidden = !resumable;
    const calibrating = TERMINAL_STATES.has(this.state) && s && doneTrials > 0;
    if ($('#calibrate-box').hidden && calibrating && this.calibrateFor !== this.id) {
      this.calibrateFor = this.id;
      $('#calibrate-note').classList.remove('bad');
      setText($('#calibrate-note'), 'The hand positions this session recorded become the patient\u2019s reach (the points it reached, as far as was comfortable).');
    }
    $('#calibrate-box').hidden = !calibrating;
    if (resumable) {
      const from = planStart + doneTrials + 1;
      setText($('#continue-plan'), `Continue plan from trial ${from}`);
      setText($('#continue-note'), `A new session for the same patient runs trials ${from} to ${planStart + total} of the plan; you start it.`);
    }
    this.hooks.t_s = this.tS;
  }

  renderTrials() {
    // How the trial ended (reached, timed out, caught, missed, aborted) and who started it.
    const outcomeTag = (t) => {
      const outcome = t.outcome || (t.completed === false ? 'aborted' : 'reached');
      const good = outcome === 'reached' || outcome === 'caught';
      const label = outcome.replace('_', ' ') + (t.robot_initiated ? ' (robot started)' : '');
      return el('span', { class: `tag ${good ? 'tag-ok' : 'tag-warn'}`, dataset: { outcome } }, label);
    };
    const body = $('#trials-body');
    const rows = [...this.trials.values()].sort((a, b) => a.index - b.index).map((t) => {
      const num = t.is_return ? null : this.targetNumber(t.target || []);
      const what = t.is_return ? `Back to start ${fmtPointCm(t.target)}` : `To target ${num ?? ''} ${fmtPointCm(t.target)}`;
      const fit = t.metrics?.min_jerk_fit;
      const selected = this.review.shown?.index === t.index;
      return el('tr', { tabindex: 0, class: selected ? 'selected' : '', title: 'Show this trial’s path and speed', dataset: { trialIndex: t.index, testid: 'trial-row' } },
        el('td', { class: 'num' }, t.index + 1),
        el('td', { class: 'movement' }, what),
        el('td', {}, t.is_return ? '' : `${this.kindLabel(t.kind)} · ${this.modeLabel(t.mode)}`),
        el('td', { class: 'num' }, fmtNum(t.movement_time_s, 2)),
        el('td', { class: 'num' }, fmtNum(t.tracking_rms_m, 2, CM_PER_M)),
        el('td', { class: 'num' }, fmtNum(t.tracking_max_m, 2, CM_PER_M)),
        el('td', { class: 'num' }, fmtNum(t.endpoint_error_m, 2, CM_PER_M)),
        el('td', { class: 'num' }, fmtNum(t.peak_speed_m_per_s, 1, CM_PER_M)),
        el('td', { class: 'num' }, fmtNum(t.metrics?.sparc, 2)),
        el('td', { class: 'num', title: fit ? (fit.adequate ? 'adequate fit' : 'not an adequate fit') : '' },
          fit ? `${fmtNum(fit.residual_area_m2, 1, 1e4)}${fit.adequate ? '' : ' ✗'}` : '—'),
        el('td', {}, outcomeTag(t)));
    });
    body.replaceChildren(...rows);
    $('#trials-empty').hidden = rows.length > 0;
    $('#trials-hint').hidden = rows.length === 0;
    this.hooks.trials = rows.length;
  }

  render() {
    if (this.textDirty) { this.textDirty = false; this.renderText(); }
    if (this.trialsDirty) { this.trialsDirty = false; this.renderTrials(); }
    if (!this.viewVisible) return;
    if (this.plot.render()) {
      this.hooks.plotUpdates = this.plot.updates;
      this.hooks.plotPoints = this.plot.points;
    }
    this.forcePlot.render();
    this.hooks.speedSamples = this.plot.samplesPushed;
    if (this.scene3d?.render()) {
      this.hooks.sceneRenders = this.scene3d.renders;
      this.hooks.trailPoints = this.scene3d.trailPoints;
    }
    if (!this.dirty) return;
    this.dirty = false;
    const current = this.currentMovement()?.movement;
    const sampled = this.preview?.movements;
    this.scene3d?.highlight(current ? current.index : null);
    this.scene3d?.setLive({ hand: this.hand, bead: this.bead, ball: this.ball });
    this.hooks.ball = this.ball;
    const pos = this.views.draw({
      plan: this.session?.plan,
      movements: sampled ? sampled.map((m) => ({ ...m, points: m.path?.position })) : this.session?.movements,
      currentMovement: current,
      hand: this.hand, bead: this.bead, ball: this.ball,
      handTrail: this.handTrail, beadTrail: this.beadTrail, reach: this.reach,
    });
    if (this.hand) {
      this.hooks.handDraws++;
      this.hooks.hand = { x: this.hand[0], y: this.hand[1], z: this.hand[2], t_s: this.tS, top: pos.top, side: pos.side };
    }
  }

  /** Redraw on resize. */
  invalidate() { this.dirty = true; if (this.review.shown) this.review.draw(); }

  /** Frames per second and the longest frame's drawing time, over each second (test hook). */
  countFrame(t0, t1) {
    this.frames++;
    this.renderMsMax = Math.max(this.renderMsMax, t1 - t0);
    if (t1 - this.frameWindowStart >= 1000) {
      this.hooks.fps = Math.round((this.frames * 1000) / (t1 - this.frameWindowStart));
      this.hooks.renderMsMax = Number(this.renderMsMax.toFixed(2));
      this.frames = 0; this.renderMsMax = 0; this.frameWindowStart = t1;
    }
  }

  openTrialRow(row) {
    if (!row || !row.dataset.trialIndex) return;
    const trial = this.trials.get(Number(row.dataset.trialIndex));
    if (!trial) return;
    for (const r of row.parentNode.children) r.classList.toggle('selected', r === row);
    this.review.show(this.id, trial, this.session);
  }
}

const SAFETY_LABELS = {
  force_clamped: 'Force limited by the safety clamp', speed_limited: 'Speed limited', breakaway: 'Orthosis breakaway: coupling released',
  telemetry_overflow: 'Telemetry samples lost', workspace_wall: 'Hand at the workspace wall', stall: 'Patient stalled',
  storage_fault: 'Stopped: the recording could not be stored',
};
// Events that are not about safety: listed, never flashed in the session bar.
const NOT_SAFETY = new Set(['assistance_changed', 'stiffness_changed', 'input_connected', 'input_ended']);
const OTHER_LABELS = { input_connected: 'Patient screen connected', input_ended: 'Patient screen disconnected' };
const SAFETY_UNITS = { force_clamped: ' N', speed_limited: ' cm/s', breakaway: ' N', workspace_wall: ' cm', stall: ' s', telemetry_overflow: ' samples', storage_fault: ' s' };
// The events' values are SI (docs/api.md "Events"); the screen shows centimetres.
const SAFETY_SCALE = { speed_limited: CM_PER_M, workspace_wall: CM_PER_M };

/** Sets a node's text only when it changed: the bar updates 50 times a second. */
function setText(node, text) {
  if (node.textContent !== text) node.textContent = text;
}

function capital(s) { return s.charAt(0).toUpperCase() + s.slice(1); }
