// The session page's notes: a textarea with Save (PATCH /api/sessions/{id} {"notes"}), "Saved"
// once the server has them. The notes the server last sent fill the textarea only while the
// therapist has not changed them, so an update of the session never overwrites what is typed.
import { api } from './api.js';
import { $, $$ } from './dom.js';

export class SessionNotes {
  constructor() {
    this.box = $('#session-notes-box');
    this.form = $('#session-notes-form');
    this.text = $('#session-notes');
    this.status = $('#session-notes-status');
    this.id = null;
    this.saved = '';   // the notes as the server has them
    this.saving = false;
    this.onSaved = null; // (session summary) => void
    this.text.addEventListener('input', () => {
      this.clearErrors();
      delete this.status.dataset.state;
      this.status.textContent = this.dirty() ? 'Not saved yet' : '';
    });
    this.form.addEventListener('submit', (e) => { e.preventDefault(); this.save(); });
  }

  dirty() { return this.text.value !== this.saved; }

  clearErrors() {
    for (const n of $$('[data-error-for]', this.form)) { n.hidden = true; n.textContent = ''; }
    this.text.classList.remove('invalid');
    this.text.removeAttribute('aria-invalid');
  }

  /** Session s (or null): shown with its notes; the same session keeps what is being typed. */
  show(s) {
    if (!s) {
      this.id = null;
      this.box.hidden = true;
      return;
    }
    const notes = s.notes ?? '';
    if (s.id !== this.id) {
      this.id = s.id;
      this.saved = notes;
      this.text.value = notes;
      this.status.textContent = '';
      delete this.status.dataset.state;
      this.clearErrors();
    } else if (!this.dirty() && !this.saving && notes !== this.saved) {
      this.saved = notes;
      this.text.value = notes;
    }
    this.box.hidden = false;
  }

  async save() {
    const id = this.id;
    if (id === null || this.saving) return;
    const notes = this.text.value;
    const button = $('#save-session-notes');
    this.clearErrors();
    this.saving = true;
    button.disabled = true;
    this.status.textContent = 'Saving…';
    delete this.status.dataset.state;
    try {
      const s = await api.updateSession(id, { notes });
      if (this.id !== id) return;
      this.saved = s && typeof s.notes === 'string' ? s.notes : notes;
      if (this.text.value === notes) this.text.value = this.saved;
      this.status.textContent = this.dirty() ? 'Saved (you have typed more since)' : 'Saved';
      this.status.dataset.state = 'saved';
      this.onSaved?.(s);
    } catch (err) {
      if (this.id !== id) return;
      this.status.textContent = '';
      const slot = $(err.field === 'notes' ? '[data-error-for="notes"]' : '[data-error-for="_form"]', this.form);
      slot.textContent = `The notes were not saved: ${err.message}`;
      slot.hidden = false;
      if (err.field === 'notes') { this.text.classList.add('invalid'); this.text.setAttribute('aria-invalid', 'true'); }
    } finally {
      this.saving = false;
      button.disabled = false;
    }
  }
}
