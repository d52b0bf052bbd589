// The patient's clinical scores (GET/POST/DELETE /api/patients/{id}/scores): the dated scores
// in a table, the form that adds one, and delete with a confirm. The form is built from the
// scales the server answers with (their range, grades and parts): choosing a scale shows its
// range or its grades, and its parts (a muscle group, a hand) when it is scored by part.
// Server errors are shown beside the field they name.
import { api } from './api.js';
import { $, el, fmtDay, todayIso } from './dom.js';
import { scoreText } from './progress_charts.js';

export class ClinicalScoresView {
  /**
   * ui: {hooks, clearErrors, showFieldError} from app.js; onChange(answer): called with each
   * new answer of GET /api/patients/{id}/scores (for the charts).
   */
  constructor(ui, onChange) {
    this.ui = ui;
    this.onChange = onChange;
    this.patientId = null;
    this.scales = [];
    this.scores = [];
    this.generation = 0;
    this.form = $('#score-form');
    this.form.addEventListener('submit', (e) => { e.preventDefault(); this.submit(); });
    $('#sf-scale').addEventListener('change', () => this.onScale());
    this.form.addEventListener('input', (e) => {
      const slot = e.target.name && $(`[data-error-for="${e.target.name}"]`, this.form);
      if (slot) { slot.hidden = true; e.target.classList.remove('invalid'); e.target.removeAttribute('aria-invalid'); }
      $('#sf-status').textContent = '';
    });
    $('#scores-body').addEventListener('click', (e) => {
      const b = e.target.closest('button[data-delete-score]');
      if (b) this.remove(Number(b.dataset.deleteScore));
    });
  }

  scale(id) { return this.scales.find((s) => s.id === id) || null; }

  /** Forgets the last patient's scores (another patient, or none, is shown). */
  reset(patientId) {
    this.generation++;
    this.patientId = patientId;
    this.scores = [];
    $('#scores-body').replaceChildren();
    $('#scores-table').hidden = true;
    $('#scores-empty').hidden = false;
    $('#scores-empty').textContent = patientId === null ? '' : 'Loading the clinical scores…';
    $('#score-action-error').hidden = true;
    $('#sf-status').textContent = '';
    this.ui.clearErrors(this.form);
    this.form.hidden = patientId === null;
    for (const id of ['#sf-score', '#sf-grade', '#sf-notes']) $(id).value = '';
    $('#sf-date').value = todayIso();
    $('#sf-date').max = todayIso();
  }

  async load(patientId) {
    if (patientId !== this.patientId) this.reset(patientId);
    const generation = ++this.generation;
    let answer;
    try {
      answer = await api.scores(patientId);
    } catch (err) {
      if (generation !== this.generation) return null;
      $('#scores-empty').textContent = `Could not load the clinical scores: ${err.message}`;
      $('#scores-empty').hidden = false;
      return null;
    }
    if (generation !== this.generation) return null;
    this.apply(answer);
    return answer;
  }

  apply(answer) {
    const first = !this.scales.length;
    this.scales = answer.scales || [];
    this.scores = answer.scores || [];
    if (first || $('#sf-scale').options.length !== this.scales.length) this.fillScales();
    this.renderTable();
    this.onChange?.(answer);
  }

  fillScales() {
    const select = $('#sf-scale');
    const was = select.value;
    select.replaceChildren(...this.scales.map((s) => el('option', { value: s.id }, `${s.abbreviation} — ${s.label}`)));
    if (this.scale(was)) select.value = was;
    this.onScale();
  }

  /** The fields of the chosen scale: its range or grades, its parts. */
  onScale() {
    const s = this.scale($('#sf-scale').value);
    for (const k of ['score', 'grade', 'part']) {
      const slot = $(`[data-error-for="${k}"]`, this.form);
      slot.hidden = true; slot.textContent = '';
    }
    for (const n of this.form.querySelectorAll('.invalid')) { n.classList.remove('invalid'); n.removeAttribute('aria-invalid'); }
    if (!s) return;
    const graded = !!s.grades?.length;
    $('#sf-score-field').hidden = graded;
    $('#sf-grade-field').hidden = !graded;
    const score = $('#sf-score');
    score.min = String(s.minimum);
    score.max = String(s.maximum);
    score.placeholder = `${s.minimum}–${s.maximum}`;
    $('#sf-score-range').textContent = `${s.minimum}–${s.maximum}${s.unit ? ` ${s.unit}` : ''}, whole numbers; ${s.better}`;
    if (graded) {
      const grade = $('#sf-grade');
      const was = grade.value;
      grade.replaceChildren(el('option', { value: '' }, 'Choose a grade'), ...s.grades.map((g) => el('option', { value: g.name }, g.name)));
      if (s.grades.some((g) => g.name === was)) grade.value = was;
      $('#sf-grade-hint').textContent = `${s.grades.map((g) => g.name).join(', ')}; ${s.better}`;
    }
    const parts = s.parts || [];
    $('#sf-part-field').hidden = !parts.length;
    if (parts.length) {
      const part = $('#sf-part');
      const was = part.value;
      $('#sf-part-label').textContent = capital(s.part_label || 'part');
      part.replaceChildren(el('option', { value: '' }, `Choose a ${s.part_label || 'part'}`), ...parts.map((p) => el('option', { value: p.id }, p.label)));
      if (parts.some((p) => p.id === was)) part.value = was;
    }
  }

  renderTable() {
    const byDate = [...this.scores].sort((a, b) => String(b.assessed_on).localeCompare(String(a.assessed_on))
      || String(b.created_at).localeCompare(String(a.created_at)) || b.id - a.id);
    $('#scores-body').replaceChildren(...byDate.map((c) => {
      const s = this.scale(c.scale);
      const part = c.part ? (s?.parts?.find((p) => p.id === c.part)?.label || c.part) : '—';
      const what = `${s?.abbreviation || c.scale} score of ${fmtDay(c.assessed_on)}${c.part ? ` (${part})` : ''}`;
      return el('tr', { dataset: { testid: 'score-row', scoreId: c.id, scale: c.scale, part: c.part || '' } },
        el('td', { class: 'h-date' }, fmtDay(c.assessed_on)),
        el('td', {}, el('abbr', { title: s?.label || c.scale }, s?.abbreviation || c.scale), el('span', { class: 'h-sub' }, s?.label || '')),
        el('td', {}, part),
        el('td', { class: 'num score-value', dataset: { testid: 'score-value' } }, scoreText(c, s)),
        el('td', { class: 'h-notes' }, c.notes ? el('span', { title: c.notes }, c.notes) : el('span', { class: 'muted' }, '—')),
        el('td', {}, c.recorded_by_username || '—'),
        el('td', {}, el('button', {
          type: 'button', class: 'btn btn-small', dataset: { deleteScore: c.id, testid: 'delete-score' }, 'aria-label': `Delete the ${what}`,
        }, 'Delete')));
    }));
    $('#scores-table').hidden = byDate.length === 0;
    $('#scores-empty').textContent = 'No clinical scores recorded yet. Add one with the form below.';
    $('#scores-empty').hidden = byDate.length > 0;
    this.ui.hooks.scores = byDate.length;
  }

  async submit() {
    const form = this.form;
    this.ui.clearErrors(form);
    $('#sf-status').textContent = '';
    const s = this.scale($('#sf-scale').value);
    if (!s || this.patientId === null) return;
    const body = { scale: s.id, assessed_on: $('#sf-date').value };
    if ($('#sf-date').validity.badInput || !body.assessed_on) {
      this.ui.showFieldError(form, { field: 'assessed_on', message: 'Give the date of the assessment (day, month and year).' });
      return;
    }
    if (s.grades?.length) {
      if ($('#sf-grade').value) body.grade = $('#sf-grade').value;
    } else {
      const text = $('#sf-score').value.trim();
      if (text === '' && $('#sf-score').validity.badInput) {
        this.ui.showFieldError(form, { field: 'score', message: `The score must be a whole number from ${s.minimum} to ${s.maximum}.` });
        return;
      }
      if (text !== '') body.score = Number(text);
    }
    if (s.parts?.length && $('#sf-part').value) body.part = $('#sf-part').value;
    const notes = $('#sf-notes').value.trim();
    if (notes) body.notes = notes;
    const btn = $('#sf-submit');
    btn.disabled = true;
    const patientId = this.patientId;
    try {
      const added = await api.addScore(patientId, body);
      if (patientId !== this.patientId) return;
      $('#sf-score').value = '';
      $('#sf-grade').value = '';
      $('#sf-notes').value = '';
      $('#sf-status').textContent = `Added: ${s.abbreviation} ${scoreText(added, s)} on ${fmtDay(added.assessed_on)}.`;
      await this.load(patientId);
    } catch (err) {
      this.ui.showFieldError(form, err);
    } finally {
      btn.disabled = false;
    }
  }

  async remove(scoreId) {
    const c = this.scores.find((x) => x.id === scoreId);
    if (!c || this.patientId === null) return;
    const s = this.scale(c.scale);
    const part = c.part ? ` (${s?.parts?.find((p) => p.id === c.part)?.label || c.part})` : '';
    if (!window.confirm(`Delete the ${s?.abbreviation || c.scale} score ${scoreText(c, s)}${part} of ${fmtDay(c.assessed_on)}? This cannot be undone.`)) return;
    const n = $('#score-action-error');
    n.hidden = true;
    try {
      await api.deleteScore(this.patientId, scoreId);
      $('#sf-status').textContent = `Deleted the ${s?.abbreviation || c.scale} score of ${fmtDay(c.assessed_on)}.`;
      await this.load(this.patientId);
    } catch (err) {
      n.textContent = `Could not delete the score: ${err.message}`;
      n.hidden = false;
    }
  }
}

function capital(s) { return s.charAt(0).toUpperCase() + s.slice(1); }
