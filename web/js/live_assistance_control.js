// The session page's "Robot assistance" and "Guidance stiffness" controls: while a session runs
// or is paused, the therapist sets how much the robot helps in the current exercise and how
// firmly it holds the arm to the path (POST /api/sessions/{id}/assistance, docs/api.md "Live
// assistance"). A change takes effect at once, eased in over half a second; the exercise's
// assist-as-needed bounds, if it has them, may hold the assistance to less. Shown as
// percentages: assistance 100 % full help, 0 % none; stiffness a share of the plan's (10–100 %).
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
    this.stiffness = { range: $('#stiffness-range'), value: $('#stiffness-value'), status: $('#stiffness-status') };
    this.planned = null; // the current exercise's planned stiffness, N/m
    this.stiffness.range.addEventListener('input', () => this.showStiffness(Number(this.stiffness.range.value)));
    this.stiffness.range.addEventListener('change', () => this.sendStiffness(Number(this.stiffness.range.value) / 100));
  }

  showStiffness(percent) {
    const nm = Number.isFinite(this.planned) ? ` (${Math.round((this.planned * percent) / 100)} N/m)` : '';
    this.stiffness.value.textContent = `${Math.round(percent)} %${nm}`;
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
      this.stiffness.status.textContent = '';
      this.lastStiffness = null;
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
      this.planned = session.plan?.exercises?.[exercise]?.stiffness_n_per_m ?? null;
      const scale = this.lastStiffness?.exercise === exercise ? this.lastStiffness.scale : 1;
      this.stiffness.range.value = String(Math.round(scale * 100));
      this.showStiffness(scale * 100);
    }
  }

  /** A stiffness_changed event: the stiffness the robot now guides with, N/m. */
  appliedStiffness(event) {
    if (!Number.isFinite(event?.value) || !(this.planned > 0)) return;
    const percent = Math.round((event.value / this.planned) * 100);
    this.stiffness.range.value = String(percent);
    this.showStiffness(percent);
    this.lastStiffness = { exercise: this.exercise, scale: event.value / this.planned };
    this.stiffness.status.textContent = `The robot now guides at ${Math.round(event.value)} N/m (${percent} % of the plan’s)${event.by ? `, set by ${event.by}` : ''}.`;
  }

  async sendStiffness(scale) {
    if (this.sessionId === null) return;
    this.sending = true;
    this.stiffness.status.textContent = 'Setting…';
    try {
      await api.post(`/api/sessions/${this.sessionId}/assistance`, { stiffness_scale: scale });
      this.lastStiffness = { exercise: this.exercise, scale };
      if (this.stiffness.status.textContent === 'Setting…')
        this.stiffness.status.textContent = `Set to ${Math.round(scale * 100)} % of the plan’s, eased in over half a second.`;
    } catch (err) {
      this.stiffness.status.textContent = `Not changed: ${err.message}`;
    } finally {
      this.sending = false;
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
