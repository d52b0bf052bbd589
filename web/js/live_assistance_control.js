// The session page's "Robot assistance" control: while a session runs or is paused, the
// therapist sets how much the robot helps in the current exercise (POST
// /api/sessions/{id}/assistance, docs/api.md "Live assistance"). The change takes effect at
// once, eased in over half a second; the exercise's assist-as-needed bounds, if it has them, may
// hold it to less. Shown as a percentage: 100 % full help, 0 % none.
import { api } from './api.js';
import { $ } from './dom.js';

const LIVE = new Set(['running', 'paused']);

export class LiveAssistanceControl {
  constructor() {
    this.box = $('#assistance-box');
    this.range = $('#assistance-range');
    this.value = $('#assistance-value');
    this.status = $('#assistance-status');
    this.sessionId = null;
    this.exercise = null;
    this.sending = false;
    this.range.addEventListener('input', () => this.showValue(Number(this.range.value)));
    this.range.addEventListener('change', () => this.send(Number(this.range.value) / 100));
  }

  showValue(percent) {
    this.value.textContent = `${Math.round(percent)} %`;
  }

  /**
   * The session and the movement under way: shown while it runs or is paused, set to the
   * current exercise's assistance when the exercise changes (or the last one asked for it).
   */
  update(session, state, movement) {
    const live = !!session && LIVE.has(state);
    this.box.hidden = !live;
    if (!live) { this.exercise = null; return; }
    if (session.id !== this.sessionId) {
      this.sessionId = session.id;
      this.exercise = null;
      this.status.textContent = '';
    }
    const exercise = movement?.exercise ?? 0;
    if (exercise !== this.exercise && !this.sending) {
      this.exercise = exercise;
      const planned = session.plan?.exercises?.[exercise]?.assistance;
      const known = this.lastSet?.exercise === exercise ? this.lastSet.value : planned;
      if (Number.isFinite(known)) {
        this.range.value = String(Math.round(known * 100));
        this.showValue(known * 100);
      }
    }
  }

  /** An assistance_changed event: what the robot applied (the rule's bounds may have held it). */
  applied(event) {
    if (!Number.isFinite(event?.value)) return;
    const percent = Math.round(event.value * 100);
    this.range.value = String(percent);
    this.showValue(percent);
    this.lastSet = { exercise: this.exercise, value: event.value };
    this.status.textContent = `The robot now helps at ${percent} %${event.by ? ` (set by ${event.by})` : ''}.`;
  }

  async send(assistance) {
    if (this.sessionId === null) return;
    this.sending = true;
    this.status.textContent = 'Setting…';
    try {
      await api.post(`/api/sessions/${this.sessionId}/assistance`, { assistance });
      this.lastSet = { exercise: this.exercise, value: assistance };
      // The robot's own word (its event, often here first) is kept over this one.
      if (this.status.textContent === 'Setting…') {
        this.status.textContent = `Set to ${Math.round(assistance * 100)} %, eased in over half a second.`;
      }
    } catch (err) {
      this.status.textContent = `Not changed: ${err.message}`;
    } finally {
      this.sending = false;
    }
  }
}
