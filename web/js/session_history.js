// The patient's session history (GET /api/patients/{id}/sessions, newest first): one row per
// session with its date, state, active and planned time, therapist, reaches reached of those
// done, the robot's share of the work, the plan's exercises by the plan schema's labels, and
// the session's notes. Sessions that ended early (aborted, interrupted) are marked.
import { el, stateBadge, fmtDayTime, fmtMinSec } from './dom.js';

const ENDED_EARLY = new Set(['aborted', 'interrupted']);
const NOTE_CHARS = 60; // longer notes open and close (two lines when closed), the whole text on hover too

/** "7 / 8 (88 %)", or "—" before any reach. */
export function reachesText(s) {
  const done = s.reaches_done ?? 0;
  if (!done) return '—';
  const reached = s.reaches_reached ?? 0;
  return `${reached} / ${done} (${Math.round((100 * reached) / done)} %)`;
}

/** "robot did 35 % of the work", or "—" when unknown. */
export function assistanceText(s) {
  const r = s.mean_assistance_ratio;
  if (typeof r !== 'number' || !Number.isFinite(r)) return '—';
  return `robot did ${Math.round(Math.min(1, Math.max(0, r)) * 100)} % of the work`;
}

/** The plan's exercises as "Point to point · Passive, Fork · Active-assisted" (each once). */
export function exercisesText(plan, kindLabel, modeLabel) {
  const ex = plan?.exercises || [];
  return [...new Set(ex.map((e) => `${kindLabel(e.kind)} · ${modeLabel(e.mode)}`))].join(', ');
}

/**
 * The rows of the history table. labels: {kindLabel, modeLabel}; open(id): what choosing a row
 * does (the row's link does the same).
 */
export function historyRows(sessions, labels, open) {
  return sessions.map((s) => {
    const early = ENDED_EARLY.has(s.state);
    const when = s.started_at || s.created_at;
    const notes = (s.notes || '').trim();
    const row = el('tr', {
      tabindex: 0, class: early ? 'ended-early' : null,
      dataset: { sessionId: s.id, testid: 'session-row', state: s.state },
    },
    el('td', { class: 'h-session', dataset: { label: 'Session' } },
      el('a', { href: `#/sessions/${s.id}` }, `Session #${s.id}`),
      el('span', { class: 'h-sub', dataset: { testid: 'history-date' } }, fmtDayTime(when)),
      s.pacing === 'fast' ? el('span', { class: 'h-sub' }, 'simulated, fast') : null),
    el('td', { class: 'h-state', dataset: { label: 'State' } }, stateBadge(s.state),
      early ? el('span', { class: 'h-early', dataset: { testid: 'history-ended-early' } },
        s.state === 'aborted' ? 'ended early: E-STOP' : 'ended early: server stopped') : null),
    el('td', { class: 'num', dataset: { testid: 'history-time', label: 'Active / planned' }, title: 'active (pauses left out) / planned' },
      el('span', { dataset: { testid: 'history-active' } }, fmtMinSec(s.active_s)),
      el('span', { class: 'muted' }, ` / ${fmtMinSec(s.duration_s)}`)),
    el('td', { dataset: { testid: 'history-therapist', label: 'Therapist' } }, s.created_by_username || '—'),
    el('td', { class: 'num', dataset: { testid: 'history-reaches', label: 'Reached' } }, reachesText(s)),
    el('td', { class: 'h-assist', dataset: { testid: 'history-assistance', label: 'Assistance' } }, assistanceText(s)),
    el('td', { class: 'h-plan', dataset: { label: 'Plan and exercises' } },
      s.plan_name ? el('span', { class: 'h-plan-name' }, s.plan_name) : null,
      el('span', { class: 'h-sub', dataset: { testid: 'history-exercises' } }, exercisesText(s.plan, labels.kindLabel, labels.modeLabel)),
      el('span', { class: 'h-sub' }, `${s.trials_completed ?? 0} of ${s.trials_total ?? '?'} movements run`)),
    el('td', { class: 'h-notes', dataset: { testid: 'history-notes', label: 'Notes' } }, notesCell(notes)));
    row.addEventListener('click', (e) => { if (!e.target.closest('a, details, button')) open(s.id); });
    row.addEventListener('keydown', (e) => { if (e.key === 'Enter' && e.target === row) open(s.id); });
    return row;
  });
}

/** Short notes as they are; longer ones cut to two lines (CSS), the whole on hover and when opened. */
function notesCell(notes) {
  if (!notes) return el('span', { class: 'muted' }, '—');
  if (notes.length <= NOTE_CHARS && !notes.includes('\n')) return el('span', { title: notes }, notes);
  return el('details', { class: 'h-notes-more', title: notes },
    el('summary', {}, el('span', { class: 'h-notes-text' }, notes)));
}
