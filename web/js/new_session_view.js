// The new-session page: the plan builder and its JSON (one plan, edit either), the server's
// preview and its field errors, points placed by clicking the preview's views, saved plans (save,
// load, and so copy and reuse), the simulated patient model and pacing, and "Create session".
import { api } from './api.js';
import { $, prettyJson, parseJsonField } from './dom.js';
import { PlanBuilder } from './plan_builder.js';
import { loadPlanFields } from './plan_fields.js';
import { PlanPreview } from './plan_preview.js';
import { PointPlacer } from './point_placer.js';
import { ExerciseLibraryView } from './exercise_library_view.js';
import { reachSummary } from './reach_outline.js';

export class NewSessionView {
  /** form helpers: {clearErrors(form), showFieldError(form, err)} from app.js; hooks: test hook. */
  constructor(hooks, formHelpers) {
    this.hooks = hooks;
    this.forms = formHelpers;
    this.form = $('#session-form');
    this.patientId = null;
    this.demo = null;
    this.savedPlans = [];
    this.loadedPlan = null; // {id, json}: the saved plan loaded, while the builder still holds it unchanged
    this.builder = new PlanBuilder($('#plan-builder'), (plan) => this.onPlanEdited(plan, 'builder'));
    this.preview = new PlanPreview({
      scene: $('#plan-3d'), top: $('#plan-preview'), side: $('#plan-preview-side'),
      speed: $('#plan-speed'), summary: $('#plan-summary'),
    }, hooks);
    this.preview.describeError = (err) => this.builder.describeError(err);
    this.placer = new PointPlacer({
      top: $('#plan-preview'), side: $('#plan-preview-side'),
      select: $('#place-select'), hint: $('#place-hint'), message: $('#place-message'),
    }, this.builder, this.preview, hooks);
    this.preview.onResult = (answer, err) => {
      this.builder.clearErrors();
      $('#err-plan').hidden = true;
      if (err && err.field && err.field.startsWith('plan') && !this.builder.showError(err)) {
        $('#err-plan').textContent = this.builder.describeError(err);
        $('#err-plan').hidden = false;
      }
      this.hooks.planFieldError = err ? (err.field || '') : null;
    };
    this.library = new ExerciseLibraryView($('#library-box'), this.builder, (plan) => this.setPlan(plan), hooks);
    this.setup();
  }

  setup() {
    const json = $('#plan-json');
    let t = null;
    json.addEventListener('input', () => {
      clearTimeout(t);
      t = setTimeout(() => {
        const parsed = parseJsonField(json.value, 'The plan');
        const slot = $('#err-plan-json');
        slot.hidden = !parsed.error;
        slot.textContent = parsed.error || '';
        if (parsed.error) return;
        this.builder.setPlan(parsed.value);
        this.onPlanEdited(parsed.value, 'json');
      }, 300);
    });
    this.form.addEventListener('input', (e) => {
      const k = e.target.name;
      const slot = k && $(`[data-error-for="${k}"]`, this.form);
      if (slot) { slot.hidden = true; e.target.classList.remove('invalid'); e.target.removeAttribute('aria-invalid'); }
    });
    $('#reset-plan').addEventListener('click', () => { this.forms.clearErrors(this.form); this.fillDemo(); });
    $('#load-plan').addEventListener('click', () => this.loadSaved());
    $('#save-plan').addEventListener('click', () => this.save());
    this.form.addEventListener('submit', (e) => { e.preventDefault(); this.create(); });
  }

  async show(patient) {
    this.forms.clearErrors(this.form);
    $('#ns-cancel').href = `#/patients/${patient.id}`;
    $('#ns-patient-name').textContent = patient.display_name;
    $('#save-plan-status').textContent = '';
    if (!this.builder.fields) {
      try {
        this.builder.useFields(await loadPlanFields(api));
      } catch (err) {
        this.forms.showFieldError(this.form, { message: `Could not load the plan's fields: ${err.message}`, code: err.code, status: err.status });
        return;
      }
      this.hooks.planSchemaLoaded = true;
    }
    this.preview.patientId = patient.id;
    const plan = this.pendingPlan;
    this.pendingPlan = null;
    if (plan) {
      this.patientId = patient.id;
      this.setPlan(plan.plan);
      if (plan.patientModel) $('#patient-model-json').value = JSON.stringify(plan.patientModel);
    } else if (this.patientId !== patient.id) {
      this.patientId = patient.id;
      await this.fillDemo();
    } else {
      this.preview.update(this.builder.getPlan());
    }
    this.loadSavedList();
    this.library.load(patient.id);
    this.showReach(patient);
  }

  /** The next show() starts from this plan (e.g. the reach calibration) instead of the demo's. */
  startWith(plan, patientModel = null) { this.pendingPlan = { plan, patientModel }; }

  async showReach(patient) {
    const slot = $('#library-reach');
    try {
      const { latest } = await api.calibrations(patient.id);
      slot.classList.toggle('warn', !latest);
      slot.textContent = latest
        ? `Places given as a share of reach are fitted to ${patient.display_name}\u2019s reach calibrated on ${latest.created_at.slice(0, 10)} (${reachSummary(latest.workspace.reach_m)}).`
        : `${patient.display_name} has no reach calibration yet: a session from these presets is refused until their reach is calibrated (patient page, \u201cCalibrate reach\u201d).`;
    } catch (err) {
      slot.textContent = `Could not read the reach calibration: ${err.message}`;
    }
  }

  async fillDemo() {
    try {
      if (!this.demo) this.demo = await api.demoPlan();
      this.setPlan(this.demo.plan);
      $('#patient-model-json').value = JSON.stringify(this.demo.patient_model || {});
      $('#pacing').value = 'realtime';
    } catch (err) {
      this.forms.showFieldError(this.form, { message: `Could not load the demo plan: ${err.message}`, code: err.code, status: err.status });
    }
  }

  setPlan(plan) {
    this.builder.setPlan(plan);
    this.onPlanEdited(this.builder.getPlan(), 'load');
  }

  onPlanEdited(plan, source) {
    if (source !== 'json') $('#plan-json').value = prettyJson(plan);
    if (this.loadedPlan && JSON.stringify(plan) !== this.loadedPlan.json) this.loadedPlan = null;
    this.placer.refresh();
    this.preview.update(plan);
  }

  async loadSavedList() {
    const id = this.patientId;
    try {
      const plans = await api.patientPlans(id);
      if (id !== this.patientId) return;
      this.savedPlans = plans;
    } catch {
      this.savedPlans = [];
    }
    const select = $('#saved-plan-select');
    const keep = select.value;
    select.replaceChildren(new Option(this.savedPlans.length ? 'Choose a saved plan…' : 'No saved plans yet', ''),
      ...this.savedPlans.map((p) => new Option(`${p.name} (${p.trials_total} movements)`, String(p.id))));
    if (this.savedPlans.some((p) => String(p.id) === keep)) select.value = keep;
    this.hooks.savedPlans = this.savedPlans.length;
  }

  loadSaved() {
    const id = Number($('#saved-plan-select').value);
    const saved = this.savedPlans.find((p) => p.id === id);
    if (!saved) return;
    this.setPlan(saved.plan);
    this.loadedPlan = { id: saved.id, json: JSON.stringify(this.builder.getPlan()) };
    $('#plan-name').value = `${saved.name} (copy)`;
    $('#save-plan-status').textContent = `Loaded “${saved.name}”. Change it and save it under a new name to keep a copy.`;
  }

  async save() {
    const name = $('#plan-name').value.trim();
    const status = $('#save-plan-status');
    this.forms.clearErrors(this.form);
    try {
      const saved = await api.savePlan(this.patientId, name, this.builder.getPlan());
      status.textContent = `Saved as “${saved.name}”.`;
      await this.loadSavedList();
      $('#saved-plan-select').value = String(saved.id);
      this.loadedPlan = { id: saved.id, json: JSON.stringify(this.builder.getPlan()) };
    } catch (err) {
      status.textContent = '';
      if (err.field && err.field.startsWith('plan') && this.builder.showError(err)) return;
      this.forms.showFieldError(this.form, err);
    }
  }

  async create() {
    this.forms.clearErrors(this.form);
    this.builder.clearErrors();
    const pmText = $('#patient-model-json').value.trim();
    const pm = pmText ? parseJsonField(pmText, 'The patient model') : { value: undefined };
    if (pm.error) {
      this.forms.showFieldError(this.form, { field: 'patient_model', message: pm.error });
      return;
    }
    const body = { patient_id: this.patientId, pacing: $('#pacing').value };
    if (this.loadedPlan) body.plan_id = this.loadedPlan.id; else body.plan = this.builder.getPlan();
    if (pm.value !== undefined) body.patient_model = pm.value;
    const btn = $('#create-session');
    btn.disabled = true;
    try {
      const s = await api.createSession(body);
      location.hash = `#/sessions/${s.id}`;
    } catch (err) {
      if (!(err.field && err.field.startsWith('plan.') && this.builder.showError(err))) this.forms.showFieldError(this.form, err);
    } finally {
      btn.disabled = false;
    }
  }

  render() { this.preview.render(); }
  resize() { this.preview.resize(); }
}
