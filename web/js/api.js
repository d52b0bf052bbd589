// REST client for the Bead API (docs/api.md). Every error becomes an ApiError carrying the
// server's {"error": {"code", "message", "field"}} so forms can show it next to the field.
//
// Authentication: the login sets the HttpOnly cookie bead_token, which the browser sends with
// every request (and the WebSocket upgrade); the CSRF token of that login (from the login or
// GET /api/auth/me) goes in X-CSRF-Token on every request but GET. A 401 on any request but
// the login fires the window event "bead:unauthorized" (the login has expired). Whether any
// answer came back goes to server_link.js.

import { serverLink } from './server_link.js';

let csrfToken = null;

export class ApiError extends Error {
  constructor(status, body, fallback) {
    const e = body && typeof body === 'object' && body.error ? body.error : null;
    super((e && e.message) || fallback || `HTTP ${status}`);
    this.name = 'ApiError';
    this.status = status; // 0 = no answer (network error)
    this.code = (e && e.code) || (status ? `http_${status}` : 'network_error');
    this.field = (e && e.field) || null;
  }
}

async function request(method, path, body) {
  const init = { method, headers: { Accept: 'application/json' }, cache: 'no-store', credentials: 'same-origin' };
  if (method !== 'GET' && csrfToken) init.headers['X-CSRF-Token'] = csrfToken;
  if (body !== undefined) {
    init.headers['Content-Type'] = 'application/json';
    init.body = JSON.stringify(body);
  }
  let res;
  try {
    res = await fetch(path, init);
  } catch (err) {
    serverLink.failed();
    throw new ApiError(0, null, `The server did not answer (${err.message}).`);
  }
  serverLink.answered();
  const text = await res.text();
  let data = null;
  if (text) {
    try { data = JSON.parse(text); } catch { data = null; }
  }
  if (!res.ok) {
    if (res.status === 401 && path !== '/api/auth/login') window.dispatchEvent(new CustomEvent('bead:unauthorized'));
    const fallback = text && !data ? text.slice(0, 200) : `${res.status} ${res.statusText}`;
    throw new ApiError(res.status, data, fallback);
  }
  return data;
}

export const api = {
  get: (path) => request('GET', path),

  /** → {token, expires_at, csrf_token, user}; the cookie is set by the answer. */
  login: async (username, password) => {
    const r = await request('POST', '/api/auth/login', { username, password });
    csrfToken = r.csrf_token;
    return r;
  },
  logout: async () => {
    try { await request('POST', '/api/auth/logout'); } finally { csrfToken = null; }
  },
  /** → {user: {id, username, role}, csrf_token}; 401 when not logged in. */
  me: async () => {
    const r = await request('GET', '/api/auth/me');
    csrfToken = r.csrf_token || null;
    return r;
  },
  post: (path, body) => request('POST', path, body),

  /** q: search text (display name or notes); includeDisabled: list disabled patients too. */
  patients: (q = '', includeDisabled = false) => {
    const params = new URLSearchParams();
    if (q) params.set('q', q);
    if (includeDisabled) params.set('include_disabled', 'true');
    const query = params.toString();
    return request('GET', `/api/patients${query ? `?${query}` : ''}`).then((r) => r.patients || []);
  },
  patient: (id) => request('GET', `/api/patients/${id}`),
  createPatient: (body) => request('POST', '/api/patients', body),
  updatePatient: (id, body) => request('PATCH', `/api/patients/${id}`, body),
  /** enabled: false disables the patient (hidden from the list, no new sessions), true enables. */
  setPatientEnabled: (id, enabled) => request('POST', `/api/patients/${id}/${enabled ? 'enable' : 'disable'}`),
  progress: (id) => request('GET', `/api/patients/${id}/progress`),
  patientPlans: (id) => request('GET', `/api/patients/${id}/plans`).then((r) => r.plans || []),
  savePlan: (id, name, plan) => request('POST', `/api/patients/${id}/plans`, { name, plan }),
  /** → {plan, duration_s, trials_total, home, workspace, movements: [{…, path: {t, position, speed}}]} */
  /** patientId: fit the plan to that patient (their arm and calibrated reach); the answer's `fitted` says how. */
  previewPlan: (plan, rateHz = 50, patientId = null) => request('POST', '/api/plans/preview',
    patientId ? { plan, rate_hz: rateHz, patient_id: patientId } : { plan, rate_hz: rateHz }),
  /** → {plan}: the reach calibration exercise of this robot. */
  calibrationPlan: () => request('GET', '/api/calibration/plan'),
  /** → {calibrations: [...] (oldest first), latest} */
  calibrations: (id) => request('GET', `/api/patients/${id}/calibrations`),
  /** body: {session_id} or {points}, and notes. */
  addCalibration: (id, body) => request('POST', `/api/patients/${id}/calibrations`, body),
  /** → {goals: [{name, label}], presets: [...]} */
  presets: () => request('GET', '/api/presets'),
  savePreset: (body) => request('POST', '/api/presets', body),
  /** → {scales: [{id, label, abbreviation, unit, better, minimum, maximum, grades?, part_label?, parts?}], scores: [...]} */
  scores: (id) => request('GET', `/api/patients/${id}/scores`),
  /** body: {scale, assessed_on, score | grade, part?, notes?} → the score (201). */
  addScore: (id, body) => request('POST', `/api/patients/${id}/scores`, body),
  deleteScore: (id, scoreId) => request('DELETE', `/api/patients/${id}/scores/${scoreId}`),
  /** body: {notes} → the session's summary. */
  updateSession: (id, body) => request('PATCH', `/api/sessions/${id}`, body),
  patientSessions: (id) => request('GET', `/api/patients/${id}/sessions`).then((r) => r.sessions || []),
  demoPlan: () => request('GET', '/api/demo-plan'),
  /** The plan's JSON Schema (draft 2020-12): every field with its default, range and help. */
  planSchema: () => request('GET', '/api/schema/plan'),
  /** spec: a trajectory spec (docs/api.md) → samples, duration_s, jerk_cost, path_length_m. */
  previewTrajectory: (spec, rateHz = 50) => request('POST', '/api/trajectories/preview', { spec, rate_hz: rateHz }),
  createSession: (body) => request('POST', '/api/sessions', body),
  session: (id) => request('GET', `/api/sessions/${id}`),
  trials: (id) => request('GET', `/api/sessions/${id}/trials`).then((r) => r.trials || []),
  events: (id) => request('GET', `/api/sessions/${id}/events`).then((r) => r.events || []),
  /** A trial's recorded path with its plan and minimum-jerk fit (the session review). */
  trialPath: (id, index, rateHz = 100) => request('GET', `/api/sessions/${id}/trials/${index}/path?rate_hz=${rateHz}`),
  /** command: start | pause | resume | stop | estop (empty body) → the session. */
  command: (id, command) => request('POST', `/api/sessions/${id}/${command}`),
  /** A patient screen for the session → {id, code, code_expires_at, url, created_at, expires_at, …} (201). */
  createDisplay: (id) => request('POST', `/api/sessions/${id}/displays`),
  /** The session's patient screens: [{id, created_at, expires_at, active, revoked, code_used, connected}]. */
  displays: (id) => request('GET', `/api/sessions/${id}/displays`).then((r) => r.displays || []),
  /** Ends (revokes) one of the session's patient screens → {id, revoked: true}. */
  revokeDisplay: (id, displayId) => request('DELETE', `/api/sessions/${id}/displays/${encodeURIComponent(displayId)}`),
  telemetryCsvUrl: (id) => `/api/sessions/${id}/telemetry?format=csv`,
  /** format: json | csv; table (csv): telemetry | trials | events. */
  exportUrl: (id, format, table) => `/api/sessions/${id}/export?format=${format}${table ? `&table=${table}` : ''}`,
  /** kind: sessions | patients; format: html | pdf. */
  reportUrl: (kind, id, format = 'html') => `/api/${kind}/${id}/report?format=${format}`,
  socketUrl: (id) => `${location.protocol === 'https:' ? 'wss' : 'ws'}://${location.host}/ws/sessions/${id}`,
};
