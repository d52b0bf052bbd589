// Patients: the sidebar list with search (display name or notes, on the server) and the
// disabled ones on request; the patient form for a new patient and for editing one; the
// patient's page with their diagnosis and onset, session history, clinical scores, progress
// charts, reports, Edit and Disable/Enable.
import { api } from './api.js';
import { $, el, fmtDateTime, fmtDay, timeSince, todayIso, SIDE_LABELS, HAND_LABELS } from './dom.js';
import { ProgressCharts } from './progress_charts.js';
import { ClinicalScoresView } from './clinical_scores_view.js';
import { ReachView } from './reach_view.js';
import { historyRows } from './session_history.js';
import { loadPlanFields } from './plan_fields.js';
import { pdfWithProgress } from './pdf_download.js';

const SIDES = { left: 'Left', right: 'Right', both: 'Both', unknown: 'Unknown' };
const HANDS = { left: 'Left', right: 'Right', ambidextrous: 'Ambidextrous', unknown: 'Unknown' };

export class PatientsView {
  /** ui: {hooks, showView, clearErrors, showFieldError, setServerStatus} from app.js. */
  constructor(ui) {
    this.ui = ui;
    this.patients = [];
    this.current = null;
    this.editing = null; // the patient the form edits (null: a new one)
    this.progress = new ProgressCharts({
      robot: $('#progress-charts'), scores: $('#score-charts'), legend: $('#progress-legend'),
      note: $('#progress-note'), scoresHeading: $('#score-charts-heading'),
    });
    this.scoresView = new ClinicalScoresView(ui, (answer) => { this.ui.hooks.scoreCharts = this.progress.showScores(answer); });
    this.reachView = new ReachView(ui.hooks, (id) => ui.calibrate?.(id));
    // Exercise kinds and modes by the plan schema's labels (raw names until it is loaded).
    this.labels = { kindLabel: (k) => (k || '').replace(/_/g, ' '), modeLabel: (m) => (m || '').replace(/_/g, '-') };
    this.labelsLoaded = null;
    this.searchTimer = null;
    this.listGeneration = 0;
    $('#patient-search').addEventListener('input', () => {
      clearTimeout(this.searchTimer);
      this.searchTimer = setTimeout(() => this.load(), 200);
    });
    $('#show-disabled').addEventListener('change', () => this.load());
    $('#toggle-patient').addEventListener('click', () => this.toggleEnabled());
    this.setupForm();
  }

  find(id) {
    return this.patients.find((p) => p.id === id) || (this.current && this.current.id === id ? this.current : null);
  }

  async load() {
    const generation = ++this.listGeneration;
    try {
      const list = await api.patients($('#patient-search').value.trim(), $('#show-disabled').checked);
      if (generation !== this.listGeneration) return;
      this.patients = list;
      this.ui.setServerStatus('');
    } catch (err) {
      if (err.status === 422) this.patients = [];
      else { this.ui.setServerStatus(`Server unreachable: ${err.message}`, true); return; }
    }
    this.renderList();
  }

  /** After a logout: nothing of the last user's list or search stays. */
  reset() {
    this.patients = [];
    this.current = null;
    $('#patient-search').value = '';
    $('#show-disabled').checked = false;
    this.renderList();
    // nor their patient's records
    this.scoresView.reset(null);
    this.progress.clear();
    $('#sessions-body').replaceChildren();
  }

  select(patient) {
    this.current = patient;
    this.renderList();
  }

  renderList() {
    const list = $('#patient-list');
    const selected = this.current ? this.current.id : null;
    list.replaceChildren(...this.patients.map((p) => el('li', {},
      el('a', {
        href: `#/patients/${p.id}`, class: [p.id === selected ? 'active' : '', p.disabled ? 'disabled' : ''].join(' ').trim(),
        dataset: { patientId: p.id, testid: 'patient-item' }, 'aria-current': p.id === selected ? 'page' : null,
      },
      el('span', { class: 'pl-name' }, p.display_name, p.disabled ? el('span', { class: 'pl-disabled' }, ' (disabled)') : null),
      el('span', { class: 'pl-meta' }, [p.affected_side && p.affected_side !== 'unknown' ? `${p.affected_side} side` : null,
        p.birth_year ? `born ${p.birth_year}` : null].filter(Boolean).join(' · ') || `#${p.id}`)))));
    const empty = $('#patient-list-empty');
    empty.textContent = $('#patient-search').value.trim() ? 'No patient matches the search.' : 'No patients yet.';
    empty.hidden = this.patients.length > 0;
    this.ui.hooks.patientsListed = this.patients.length;
  }

  // ---- the form: new and edit ------------------------------------------------------------

  setupForm() {
    const form = $('#patient-form');
    form.addEventListener('input', (e) => {
      const k = e.target.name;
      const slot = k && $(`[data-error-for="${k}"]`, form);
      if (slot) { slot.hidden = true; e.target.classList.remove('invalid'); e.target.removeAttribute('aria-invalid'); }
    });
    form.addEventListener('submit', async (e) => {
      e.preventDefault();
      this.ui.clearErrors(form);
      const body = { display_name: form.display_name.value };
      const by = form.birth_year.value.trim();
      if (by !== '') body.birth_year = Number(by);
      else if (form.birth_year.validity.badInput) {
        this.ui.showFieldError(form, { field: 'birth_year', message: 'birth_year must be a whole number (e.g. 1958)' });
        return;
      } else if (this.editing) body.birth_year = null;
      body.affected_side = form.affected_side.value;
      body.dominant_hand = form.dominant_hand.value;
      if (this.editing || form.diagnosis.value.trim() !== '') body.diagnosis = form.diagnosis.value.trim();
      const onset = form.onset_date.value;
      if (form.onset_date.validity.badInput) {
        this.ui.showFieldError(form, { field: 'onset_date', message: 'The onset date is not a whole date: give its day, month and year, or clear it.' });
        return;
      }
      if (onset) body.onset_date = onset;
      else if (this.editing) body.onset_date = null;
      if (this.editing || form.notes.value.trim() !== '') body.notes = form.notes.value;
      const btn = $('#pf-submit');
      btn.disabled = true;
      try {
        const p = this.editing ? await api.updatePatient(this.editing.id, body) : await api.createPatient(body);
        form.reset();
        await this.load();
        location.hash = `#/patients/${p.id}`;
      } catch (err) {
        this.ui.showFieldError(form, err);
      } finally {
        btn.disabled = false;
      }
    });
  }

  /** The form for a new patient (patientId null) or for editing one. */
  async showForm(patientId) {
    this.ui.showView('new-patient');
    const form = $('#patient-form');
    this.ui.clearErrors(form);
    form.reset();
    this.editing = null;
    $('#patient-form-title').textContent = 'New patient';
    $('#pf-submit').textContent = 'Create patient';
    $('#pf-cancel').href = '#/';
    $('#pf-onset-date').max = todayIso();
    if (patientId !== null) {
      let p;
      try {
        p = await api.patient(patientId);
      } catch (err) {
        this.ui.showFieldError(form, { message: err.status === 404 ? `Patient ${patientId} not found.` : err.message });
        return;
      }
      this.editing = p;
      this.select(p);
      $('#patient-form-title').textContent = `Edit ${p.display_name}`;
      $('#pf-submit').textContent = 'Save changes';
      $('#pf-cancel').href = `#/patients/${p.id}`;
      form.display_name.value = p.display_name;
      form.birth_year.value = p.birth_year ?? '';
      form.affected_side.value = p.affected_side || 'unknown';
      form.dominant_hand.value = p.dominant_hand || 'unknown';
      form.diagnosis.value = p.diagnosis || '';
      form.onset_date.value = p.onset_date || '';
      form.notes.value = p.notes || '';
    } else {
      this.select(null);
    }
    $('#pf-display-name').focus();
  }

  // ---- the patient's page -------------------------------------------------------------------

  async show(id) {
    this.ui.showView('patient');
    $('#patient-action-error').hidden = true;
    let p;
    try {
      p = await api.patient(id);
    } catch (err) {
      this.current = null;
      $('#patient-name').textContent = err.status === 404 ? `Patient ${id} not found` : 'Could not load the patient';
      $('#patient-details').textContent = err.status === 404 ? '' : err.message;
      $('#sessions-body').replaceChildren();
      $('#sessions-empty').hidden = true;
      $('#patient-notes').hidden = true;
      $('#patient-facts').hidden = true;
      this.scoresView.reset(null);
      this.reachView.reset(null);
      for (const sel of ['#new-session', '#edit-patient', '#toggle-patient', '#patient-report', '#patient-report-pdf', '#patient-disabled-badge']) $(sel).hidden = true;
      this.progress.clear();
      this.renderList();
      return;
    }
    if (!this.current || this.current.id !== p.id) { this.progress.clear(); this.scoresView.reset(p.id); this.reachView.reset(p.id); }
    this.renderPatient(p);
    await Promise.all([this.loadSessions(p.id), this.loadProgress(p.id), this.scoresView.load(p.id), this.reachView.load(p.id)]);
  }

  renderPatient(p) {
    this.select(p);
    $('#patient-name').textContent = p.display_name;
    $('#patient-disabled-badge').hidden = !p.disabled;
    $('#patient-facts').hidden = false;
    const diagnosis = $('#patient-diagnosis');
    diagnosis.textContent = p.diagnosis || 'not recorded';
    diagnosis.classList.toggle('muted', !p.diagnosis);
    const onset = $('#patient-onset');
    onset.textContent = p.onset_date ? `${fmtDay(p.onset_date)}, ${timeSince(p.onset_date)}` : 'not recorded';
    onset.classList.toggle('muted', !p.onset_date);
    onset.title = p.onset_date ? `onset ${fmtDay(p.onset_date)}, ${timeSince(p.onset_date)}` : '';
    $('#patient-side').textContent = SIDES[p.affected_side] || p.affected_side || 'Unknown';
    $('#patient-side').title = SIDE_LABELS[p.affected_side] || '';
    $('#patient-hand').textContent = HANDS[p.dominant_hand] || p.dominant_hand || 'Unknown';
    $('#patient-hand').title = HAND_LABELS[p.dominant_hand] || '';
    $('#patient-details').textContent = [p.birth_year ? `born ${p.birth_year}` : null, `added ${fmtDateTime(p.created_at)}`,
      p.disabled ? `disabled ${fmtDateTime(p.disabled_at)}` : null].filter(Boolean).join(' · ');
    const notes = $('#patient-notes');
    notes.textContent = p.notes || '';
    notes.hidden = !p.notes;
    const ns = $('#new-session');
    ns.href = `#/patients/${p.id}/new-session`;
    ns.hidden = !!p.disabled;
    $('#edit-patient').href = `#/patients/${p.id}/edit`;
    $('#edit-patient').hidden = false;
    const toggle = $('#toggle-patient');
    toggle.hidden = false;
    toggle.textContent = p.disabled ? 'Enable' : 'Disable';
    toggle.title = p.disabled ? 'Enable the patient again: they are listed and can have new sessions'
      : 'Disable the patient: hidden from the list and no new sessions; their records are kept';
    $('#patient-report').href = api.reportUrl('patients', p.id);
    $('#patient-report-pdf').href = api.reportUrl('patients', p.id, 'pdf');
    $('#patient-report-pdf').setAttribute('download', `patient-${p.id}-report.pdf`);
    pdfWithProgress($('#patient-report-pdf'), $('#patient-report-pdf-status'));
    $('#patient-report').hidden = $('#patient-report-pdf').hidden = false;
  }

  async toggleEnabled() {
    const p = this.current;
    if (!p) return;
    if (!p.disabled && !window.confirm(`Disable ${p.display_name}? They will be hidden from the patient list and cannot have new sessions. Their records are kept, and you can enable them again.`)) return;
    try {
      const updated = await api.setPatientEnabled(p.id, !!p.disabled);
      this.renderPatient(updated);
      await this.load();
    } catch (err) {
      const n = $('#patient-action-error');
      n.textContent = `${p.disabled ? 'Enable' : 'Disable'} failed: ${err.message}`;
      n.hidden = false;
    }
  }

  async loadSessions(patientId) {
    let sessions = [];
    try {
      sessions = await api.patientSessions(patientId);
    } catch (err) {
      $('#sessions-empty').textContent = `Could not load the sessions: ${err.message}`;
      $('#sessions-empty').hidden = false;
      return;
    }
    if (!this.current || this.current.id !== patientId) return;
    await this.loadLabels();
    if (!this.current || this.current.id !== patientId) return;
    $('#sessions-body').replaceChildren(...historyRows(sessions, this.labels, (id) => { location.hash = `#/sessions/${id}`; }));
    $('#sessions-empty').textContent = 'No sessions yet. Use “New session” to plan one.';
    $('#sessions-empty').hidden = sessions.length > 0;
    $('#sessions-table').hidden = sessions.length === 0;
  }

  /** The plan schema's labels of kinds and modes, for the history and the charts (once). */
  loadLabels() {
    if (!this.labelsLoaded) {
      this.labelsLoaded = loadPlanFields(api).then((f) => {
        this.labels = { kindLabel: (k) => f.kindLabel(k), modeLabel: (m) => f.modeLabel(m) };
        this.progress.setModeLabel(this.labels.modeLabel);
      }).catch(() => { this.labelsLoaded = null; });
    }
    return this.labelsLoaded;
  }

  async loadProgress(patientId) {
    try {
      const progress = await api.progress(patientId);
      if (!this.current || this.current.id !== patientId) return;
      await this.loadLabels();
      if (!this.current || this.current.id !== patientId) return;
      this.ui.hooks.progressCharts = this.progress.showProgress(progress);
    } catch (err) {
      this.ui.hooks.progressCharts = 0;
      $('#progress-charts').replaceChildren(el('p', { class: 'muted small' }, `Could not load the progress: ${err.message}`));
    }
  }
}
