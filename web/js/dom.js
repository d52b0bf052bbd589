// Small DOM and formatting helpers. User data only ever goes in through textContent.

/** el('td', {class: 'num', dataset: {x: 1}}, 'text', childNode, ...) */
export function el(tag, attrs = {}, ...children) {
  const node = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs || {})) {
    if (v === undefined || v === null || v === false) continue;
    if (k === 'class') node.className = v;
    else if (k === 'dataset') Object.assign(node.dataset, v);
    else if (k.startsWith('on') && typeof v === 'function') node.addEventListener(k.slice(2), v);
    else if (v === true) node.setAttribute(k, '');
    else node.setAttribute(k, String(v));
  }
  for (const c of children.flat()) {
    if (c === undefined || c === null || c === false) continue;
    node.append(c instanceof Node ? c : document.createTextNode(String(c)));
  }
  return node;
}

export const $ = (sel, root = document) => root.querySelector(sel);
export const $$ = (sel, root = document) => [...root.querySelectorAll(sel)];

export const TERMINAL_STATES = new Set(['completed', 'stopped', 'aborted', 'interrupted']);
export const ACTIVE_STATES = new Set(['running', 'paused']);

export const STATE_LABELS = {
  created: 'Ready',
  running: 'Running',
  paused: 'Paused',
  completed: 'Completed',
  stopped: 'Stopped',
  aborted: 'Aborted',
  interrupted: 'Interrupted',
};

/** A state badge; data-state carries the raw state for CSS and tests. */
export function stateBadge(state) {
  return el('span', { class: 'badge', dataset: { state: state || 'unknown' }, title: state || '' }, STATE_LABELS[state] || state || '—');
}

export function fmtDateTime(iso) {
  if (!iso) return '—';
  const d = new Date(iso);
  if (Number.isNaN(d.getTime())) return iso;
  return d.toLocaleString(undefined, { dateStyle: 'medium', timeStyle: 'short' });
}

/** Session time in seconds as m:ss.s */
export function fmtClock(s) {
  if (typeof s !== 'number' || !Number.isFinite(s)) return '—';
  const m = Math.floor(s / 60);
  const rest = s - m * 60;
  return `${m}:${rest.toFixed(1).padStart(4, '0')}`;
}

export function fmtNum(v, digits = 2, scale = 1) {
  return typeof v === 'number' && Number.isFinite(v) ? (v * scale).toFixed(digits) : '—';
}

// The API and the plan are in SI; the screen shows lengths in cm and speeds in cm/s.
export const CM_PER_M = 100;
const SCREEN_UNITS = { m: 'cm', 'm/s': 'cm/s' };
/** How a value in `unit` is shown: {unit, scale} (metres as cm, m/s as cm/s, others as they are). */
export function screenUnit(unit) {
  return SCREEN_UNITS[unit] ? { unit: SCREEN_UNITS[unit], scale: CM_PER_M } : { unit, scale: 1 };
}

/** A point [x, y, z] in metres, shown in centimetres. */
export function fmtPointCm(p) {
  if (!Array.isArray(p)) return '—';
  return `(${p.map((v) => String(Number((v * CM_PER_M).toFixed(1)))).join(', ')}) cm`;
}

export const SIDE_LABELS = { left: 'Left side affected', right: 'Right side affected', both: 'Both sides affected', unknown: 'Affected side unknown' };

/** JSON with arrays of numbers kept on one line, so plans read like the API docs. */
export function prettyJson(value) {
  return JSON.stringify(value, null, 2).replace(/\[\s+([-\d.eE+,\s]+?)\s+\]/g, (_, inner) =>
    `[${inner.split(/,\s*/).map((s) => s.trim()).join(', ')}]`);
}

/** JSON.parse with a message that names the line and column; `at` is the offset of the fault. */
export function parseJsonField(text, what) {
  try {
    return { value: JSON.parse(text) };
  } catch (err) {
    const m = /position (\d+)/.exec(err.message);
    let at = m ? Number(m[1]) : scanJson(text).errorAt;
    if (at === null || at === undefined) at = text.length;
    const before = text.slice(0, at).split('\n');
    const reason = err.message.replace(/,\s*(\.\.\.)?"[\s\S]*"\s+is not valid JSON$/, '').replace(/ in JSON at position \d+.*$/, '');
    return { error: `${what} is not valid JSON (line ${before.length}, column ${before.at(-1).length + 1}): ${reason}`, at };
  }
}

/**
 * Scans JSON text: `spans` maps each value's path (JSON of its keys, e.g. '["exercises",0]') to
 * its {start, end} character offsets; `errorAt` is where the text stops being JSON (or null).
 * Literals are not checked in detail; JSON.parse stays the judge of validity.
 */
export function scanJson(text) {
  const spans = new Map();
  let i = 0;
  const n = text.length;
  const fail = () => { throw new RangeError('bad json'); };
  const ws = () => { while (i < n && /\s/.test(text[i])) i++; };
  const need = (c) => { ws(); if (text[i] !== c) fail(); i++; };
  const str = () => {
    ws();
    const s = i;
    if (text[i] !== '"') fail();
    i++;
    while (i < n && text[i] !== '"') { if (text[i] === '\\') i++; i++; }
    if (i >= n) fail();
    i++;
    return JSON.parse(text.slice(s, i));
  };
  const value = (p) => {
    ws();
    const start = i;
    const c = text[i];
    if (c === '{') {
      i++; ws();
      if (text[i] === '}') i++;
      else for (;;) {
        const k = str(); need(':'); value([...p, k]); ws();
        if (text[i] === ',') { i++; continue; }
        need('}'); break;
      }
    } else if (c === '[') {
      i++; ws();
      if (text[i] === ']') i++;
      else for (let k = 0; ; k++) {
        value([...p, k]); ws();
        if (text[i] === ',') { i++; continue; }
        need(']'); break;
      }
    } else if (c === '"') {
      str();
    } else {
      while (i < n && /[-+.\w]/.test(text[i])) i++;
      if (i === start) fail();
    }
    spans.set(JSON.stringify(p), { start, end: i });
  };
  try {
    value([]);
    ws();
    if (i < n) fail();
  } catch (err) {
    if (!(err instanceof RangeError) && !(err instanceof SyntaxError)) throw err;
    return { spans, errorAt: Math.min(i, n) };
  }
  return { spans, errorAt: null };
}

/**
 * Where the value at `path` (e.g. "exercises[0].targets[1]") sits in the JSON `text`:
 * {start, end} character offsets, or the nearest enclosing value that exists, or null.
 */
export function locateJsonPath(text, path) {
  const want = [];
  String(path || '').replace(/\[(\d+)\]|([^.[\]]+)/g, (_, idx, key) => { want.push(idx !== undefined ? Number(idx) : key); return ''; });
  const { spans, errorAt } = scanJson(text);
  if (errorAt !== null) return null;
  for (let len = want.length; len >= 0; len--) {
    const span = spans.get(JSON.stringify(want.slice(0, len)));
    if (span) return span;
  }
  return null;
}

export const HAND_LABELS = { left: 'Left-handed', right: 'Right-handed', ambidextrous: 'Ambidextrous', unknown: 'Dominant hand unknown' };

const MONTHS = ['Jan', 'Feb', 'Mar', 'Apr', 'May', 'Jun', 'Jul', 'Aug', 'Sep', 'Oct', 'Nov', 'Dec'];

/** A calendar date "YYYY-MM-DD" as a local Date at noon (null when it is not one). */
export function parseDay(text) {
  const m = /^(\d{4})-(\d{2})-(\d{2})$/.exec(text || '');
  if (!m) return null;
  const d = new Date(Number(m[1]), Number(m[2]) - 1, Number(m[3]), 12);
  return Number.isNaN(d.getTime()) ? null : d;
}

/** Today as "YYYY-MM-DD" in local time (what an <input type="date"> takes). */
export function todayIso(now = new Date()) {
  return `${now.getFullYear()}-${String(now.getMonth() + 1).padStart(2, '0')}-${String(now.getDate()).padStart(2, '0')}`;
}

/** A date as "14 Mar 2026" (day, month's name, year: read the same in every locale). */
export function fmtDay(value) {
  const d = value instanceof Date ? value : parseDay(value) || (value ? new Date(value) : null);
  if (!d || Number.isNaN(d.getTime())) return value || '—';
  return `${d.getDate()} ${MONTHS[d.getMonth()]} ${d.getFullYear()}`;
}

/** A date and time as "14 Mar 2026, 09:30" (local time). */
export function fmtDayTime(iso) {
  if (!iso) return '—';
  const d = new Date(iso);
  if (Number.isNaN(d.getTime())) return iso;
  return `${fmtDay(d)}, ${String(d.getHours()).padStart(2, '0')}:${String(d.getMinutes()).padStart(2, '0')}`;
}

/** The short name of a month (0 = Jan). */
export const monthName = (i) => MONTHS[i];

/** How long ago a calendar date was, in words: "today", "5 days ago", "9 months ago", "2 years 3 months ago". */
export function timeSince(day, now = new Date()) {
  const d = day instanceof Date ? day : parseDay(day);
  if (!d) return '';
  const today = new Date(now.getFullYear(), now.getMonth(), now.getDate(), 12);
  const days = Math.round((today - new Date(d.getFullYear(), d.getMonth(), d.getDate(), 12)) / 86_400_000);
  const plural = (n, w) => `${n} ${w}${n === 1 ? '' : 's'}`;
  if (days < 0) return 'a date in the future';
  if (days === 0) return 'today';
  if (days === 1) return 'yesterday';
  if (days < 14) return `${plural(days, 'day')} ago`;
  let months = (today.getFullYear() - d.getFullYear()) * 12 + today.getMonth() - d.getMonth();
  if (today.getDate() < d.getDate()) months--;
  if (months < 2) return `${plural(Math.floor(days / 7), 'week')} ago`;
  if (months < 24) return `${plural(months, 'month')} ago`;
  const years = Math.floor(months / 12);
  const rest = months % 12;
  return `${plural(years, 'year')}${rest ? ` ${plural(rest, 'month')}` : ''} ago`;
}

/** A duration in seconds as m:ss (h:mm:ss from an hour), rounded to the second. */
export function fmtMinSec(s) {
  if (typeof s !== 'number' || !Number.isFinite(s) || s < 0) return '—';
  const t = Math.round(s);
  const h = Math.floor(t / 3600);
  const m = Math.floor((t % 3600) / 60);
  const sec = String(t % 60).padStart(2, '0');
  return h ? `${h}:${String(m).padStart(2, '0')}:${sec}` : `${m}:${sec}`;
}
