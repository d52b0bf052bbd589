// Bead dashboard: hash routes, patients, session planning, and the session controller.
//   #/                         welcome
//   #/patients/new             new patient form
//   #/patients/{id}            patient with their sessions
//   #/patients/{id}/new-session  plan a session (demo plan prefilled)
//   #/sessions/{id}            session controls and live view
import { api } from './api.js';
import { $, $$, el, stateBadge, fmtDateTime, prettyJson, parseJsonField, locateJsonPath, SIDE_LABELS, ACTIVE_STATES } from './dom.js';
import { SessionController } from './session_controller.js';
import { WorkspaceViews, inWorkspace } from './workspace_views.js';
import { PlannedSpeedPlot } from './planned_speed_plot.js';

// Test hook, read by tests/browser (documented in web/README.md). Counters only; no control.
const hooks = (window.__bead = {
  version: 1,
  ready: false,
  user: null,            // the logged-in username
  route: null,
  sessionId: null,
  state: null,
  t_s: null,
  socket: 'closed',
  framesReceived: 0,
  speedSamples: 0,
  plotUpdates: 0,
  plotPoints: 0,
  hand: null,
  handDraws: 0,
  trials: 0,
  estopRequests: 0,
  planPreviews: 0,       // plans previewed by the server
  planSpeedPoints: 0,    // points of the planned speed plot
  planPreviewError: null,
});

const controller = new SessionController(hooks);
let patients = [];
let demo = null;          // {plan, patient_model} from GET /api/demo-plan
let currentPatient = null;

// ---- helpers -------------------------------------------------------------------------

function showView(name) {
  for (const v of $$('.view')) v.hidden = v.dataset.view !== name;
  controller.setViewVisible(name === 'session');
  hooks.route = name;
}

function clearErrors(form) {
  for (const n of $$('[data-error-for]', form)) { n.hidden = true; n.textContent = ''; }
  for (const n of $$('.invalid', form)) n.classList.remove('invalid');
}

/** Puts an ApiError next to its field (the longest matching data-error-for prefix), else on the form. */
function showFieldError(form, err, fieldMap = {}) {
  const field = err.field || '';
  let slot = null;
  let key = null;
  for (const n of $$('[data-error-for]', form)) {
    const k = n.dataset.errorFor;
    if (k === '_form') continue;
    if (field === k || field.startsWith(`${k}.`) || field.startsWith(`${k}[`)) {
      if (!key || k.length > key.length) { slot = n; key = k; }
    }
  }
  const named = !field || field === key || err.message.includes(field);
  const text = slot && !named ? `${field}: ${err.message}` : err.message;
  const codeNote = err.code && err.status ? ` (${err.status} ${err.code})` : '';
  if (!slot) {
    slot = $('[data-error-for="_form"]', form);
    slot.textContent = `${field && !err.message.includes(field) ? `${field}: ` : ''}${err.message}${codeNote}`;
  } else {
    slot.textContent = text + codeNote;
    const input = fieldMap[key] ? $(fieldMap[key], form) : $(`[name="${key}"]`, form);
    if (input) {
      input.classList.add('invalid');
      input.setAttribute('aria-invalid', 'true');
      input.focus();
      if (input.tagName === 'TEXTAREA' && input.classList.contains('code')) selectJsonPath(input, field.slice(key.length));
    }
  }
  slot.hidden = false;
}

/** Selects the value a field path names (e.g. ".exercises[0].targets[1]") in a JSON textarea. */
function selectJsonPath(textarea, subPath) {
  const span = locateJsonPath(textarea.value, subPath.replace(/^\./, ''));
  if (!span) return;
  textarea.setSelectionRange(span.start, span.end);
  const line = textarea.value.slice(0, span.start).split('\n').length - 1;
  const lh = parseFloat(getComputedStyle(textarea).lineHeight) || 18;
  textarea.scrollTop = Math.max(0, (line - 2) * lh);
}

function setServerStatus(text, bad) {
  const n = $('#server-status');
  n.textContent = text;
  n.classList.toggle('bad', !!bad);
}

// ---- login -----------------------------------------------------------------------------

let user = null; // {id, username, role} once logged in

function showLogin(reason) {
  user = null;
  hooks.user = null;
  document.body.dataset.auth = 'out';
  $('#user-area').hidden = true;
  patients = []; currentPatient = null; renderPatientList();
  showView('login');
  const r = $('#login-reason');
  r.hidden = !reason;
  r.textContent = reason || '';
  clearErrors($('#login-form'));
  $('#login-username').focus();
}

function setUser(u) {
  user = u;
  hooks.user = u.username;
  document.body.dataset.auth = 'in';
  $('#user-name').textContent = u.username;
  $('#user-role').textContent = u.role;
  $('#user-area').hidden = false;
}

function setupLogin() {
  const form = $('#login-form');
  form.addEventListener('submit', async (e) => {
    e.preventDefault();
    clearErrors(form);
    const submit = $('#login-submit');
    submit.disabled = true;
    try {
      const r = await api.login($('#login-username').value.trim(), $('#login-password').value);
      $('#login-password').value = '';
      setUser(r.user);
      await loadPatients();
      await route();
    } catch (err) {
      showFieldError(form, err);
    } finally {
      submit.disabled = false;
    }
  });
  $('#logout').addEventListener('click', async () => {
    try { await api.logout(); } catch { /* logged out locally either way */ }
    showLogin('You have logged out.');
  });
  // An expired login: ask again, and come back to the same page. The session bar (and its
  // E-STOP) stays, and the live link keeps working.
  window.addEventListener('bead:unauthorized', () => {
    if (user) showLogin('Your login has expired. Log in again to go on where you were.');
  });
  // Keep the login alive while a session runs (its idle expiry would otherwise run out while the
  // therapist only watches the live view).
  setInterval(() => { if (user && ACTIVE_STATES.has(controller.state)) api.me().catch(() => {}); }, 5 * 60_000);
}

// ---- patients --------------------------------------------------------------------------

async function loadPatients() {
  try {
    patients = await api.patients();
    setServerStatus('');
  } catch (err) {
    setServerStatus(`Server unreachable: ${err.message}`, true);
    return;
  }
  renderPatientList();
}

function renderPatientList() {
  const list = $('#patient-list');
  const selected = currentPatient ? currentPatient.id : null;
  list.replaceChildren(...patients.map((p) => el('li', {},
    el('a', {
      href: `#/patients/${p.id}`, class: p.id === selected ? 'active' : '',
      dataset: { patientId: p.id, testid: 'patient-item' }, 'aria-current': p.id === selected ? 'page' : null,
    },
    el('span', { class: 'pl-name' }, p.display_name),
    el('span', { class: 'pl-meta' }, [p.affected_side && p.affected_side !== 'unknown' ? `${p.affected_side} side` : null,
      p.birth_year ? `born ${p.birth_year}` : null].filter(Boolean).join(' · ') || `#${p.id}`)))));
  $('#patient-list-empty').hidden = patients.length > 0;
}

function setupPatientForm() {
  const form = $('#patient-form');
  form.addEventListener('input', (e) => {
    const k = e.target.name;
    const slot = k && $(`[data-error-for="${k}"]`, form);
    if (slot) { slot.hidden = true; e.target.classList.remove('invalid'); e.target.removeAttribute('aria-invalid'); }
  });
  form.addEventListener('submit', async (e) => {
    e.preventDefault();
    clearErrors(form);
    const body = { display_name: form.display_name.value };
    const by = form.birth_year.value.trim();
    if (by !== '') body.birth_year = Number(by);
    else if (form.birth_year.validity.badInput) {
      showFieldError(form, { field: 'birth_year', message: 'birth_year must be a whole number (e.g. 1958)' });
      return;
    }
    body.affected_side = form.affected_side.value;
    if (form.notes.value.trim() !== '') body.notes = form.notes.value;
    const btn = $('#pf-submit');
    btn.disabled = true;
    try {
      const p = await api.createPatient(body);
      form.reset();
      await loadPatients();
      location.hash = `#/patients/${p.id}`;
    } catch (err) {
      showFieldError(form, err);
    } finally {
      btn.disabled = false;
    }
  });
}

async function showPatient(id) {
  showView('patient');
  let p;
  try {
    p = await api.patient(id);
  } catch (err) {
    currentPatient = null;
    $('#patient-name').textContent = err.status === 404 ? `Patient ${id} not found` : 'Could not load the patient';
    $('#patient-details').textContent = err.status === 404 ? '' : err.message;
    $('#sessions-body').replaceChildren();
    $('#sessions-empty').hidden = true;
    $('#patient-notes').hidden = true;
    $('#new-session').hidden = true;
    $('#patient-report').hidden = $('#patient-report-pdf').hidden = true;
    renderPatientList();
    return;
  }
  currentPatient = p;
  renderPatientList();
  $('#patient-name').textContent = p.display_name;
  $('#patient-details').textContent = [SIDE_LABELS[p.affected_side] || p.affected_side,
    p.birth_year ? `born ${p.birth_year}` : null, `added ${fmtDateTime(p.created_at)}`].filter(Boolean).join(' · ');
  const notes = $('#patient-notes');
  notes.textContent = p.notes || '';
  notes.hidden = !p.notes;
  $('#new-session').href = `#/patients/${p.id}/new-session`;
  $('#new-session').hidden = false;
  $('#patient-report').href = api.reportUrl('patients', p.id);
  $('#patient-report-pdf').href = api.reportUrl('patients', p.id, 'pdf');
  $('#patient-report-pdf').setAttribute('download', `patient-${p.id}-report.pdf`);
  $('#patient-report').hidden = $('#patient-report-pdf').hidden = false;
  await loadSessions(p.id);
}

async function loadSessions(patientId) {
  let sessions = [];
  try {
    sessions = await api.patientSessions(patientId);
  } catch (err) {
    $('#sessions-empty').textContent = `Could not load the sessions: ${err.message}`;
    $('#sessions-empty').hidden = false;
    return;
  }
  if (!currentPatient || currentPatient.id !== patientId) return;
  $('#sessions-body').replaceChildren(...sessions.map((s) => {
    const row = el('tr', { tabindex: 0, dataset: { sessionId: s.id, testid: 'session-row' } },
      el('td', {}, el('a', { href: `#/sessions/${s.id}` }, `Session #${s.id}`)),
      el('td', {}, stateBadge(s.state)),
      el('td', {}, fmtDateTime(s.created_at)),
      el('td', { class: 'num' }, `${s.trials_completed ?? 0} / ${s.trials_total ?? '?'}`),
      el('td', {}, s.pacing || ''));
    const go = () => { location.hash = `#/sessions/${s.id}`; };
    row.addEventListener('click', (e) => { if (!e.target.closest('a')) go(); });
    row.addEventListener('keydown', (e) => { if (e.key === 'Enter') go(); });
    return row;
  }));
  $('#sessions-empty').textContent = 'No sessions yet. Use “New session” to plan one.';
  $('#sessions-empty').hidden = sessions.length > 0;
  $('#sessions-table').hidden = sessions.length === 0;
}

// ---- new session -----------------------------------------------------------------------

let preview = null;

async function getDemo() {
  if (!demo) demo = await api.demoPlan();
  return demo;
}

async function showNewSession(patientId) {
  showView('new-session');
  const form = $('#session-form');
  clearErrors(form);
  form.dataset.patientId = patientId;
  $('#ns-cancel').href = `#/patients/${patientId}`;
  try {
    const p = currentPatient && currentPatient.id === patientId ? currentPatient : await api.patient(patientId);
    currentPatient = p;
    renderPatientList();
    $('#ns-patient-name').textContent = p.display_name;
  } catch (err) {
    $('#ns-patient-name').textContent = `patient ${patientId}`;
  }
  if (!$('#plan-json').value.trim() || form.dataset.filledFor !== String(patientId)) await fillDemo();
  form.dataset.filledFor = String(patientId);
  updatePreview();
}

async function fillDemo() {
  const form = $('#session-form');
  try {
    const d = await getDemo();
    $('#plan-json').value = prettyJson(d.plan);
    $('#patient-model-json').value = JSON.stringify(d.patient_model || {});
    $('#pacing').value = 'realtime';
  } catch (err) {
    showFieldError(form, { message: `Could not load the demo plan: ${err.message}`, code: err.code, status: err.status });
  }
  updatePreview();
}

/** Movements as the server derives them, for the preview only (rest before each movement). */
function previewMovements(plan) {
  const out = [];
  let clock = 0;
  (plan?.exercises || []).forEach((ex, exercise) => {
    const start = Array.isArray(ex.start) ? ex.start : [0, 0, 0];
    const reps = Number.isInteger(ex.repetitions) ? ex.repetitions : 1;
    const targets = Array.isArray(ex.targets) ? ex.targets.filter((t) => Array.isArray(t) && t.length === 3) : [];
    const duration = typeof ex.duration_s === 'number' ? ex.duration_s : 2.0;
    const rest = typeof ex.rest_s === 'number' ? ex.rest_s : 0.5;
    const add = (from, to, isReturn) => {
      clock += rest;
      out.push({ index: out.length, exercise, from, to, is_return: isReturn, start_s: clock, duration_s: duration, time_map: ex.time_map });
      clock += duration;
    };
    let at = start;
    for (let r = 0; r < Math.min(reps, 100); r++) {
      for (const t of targets) {
        add(at, t, false);
        at = t;
        if (ex.return_to_start) { add(t, start, true); at = start; }
      }
    }
  });
  return out;
}

// The server samples each planned movement (POST /api/trajectories/preview): the paths and the
// planned speed profile come from the engine's own trajectories. Debounced while typing; a
// newer plan discards the answers for an older one.
const MAX_PREVIEWED_MOVEMENTS = 40;
let planSpeed = null;
let previewTimer = null;
let previewGeneration = 0;

function schedulePlanPreview(plan, movements) {
  clearTimeout(previewTimer);
  const generation = ++previewGeneration;
  previewTimer = setTimeout(() => previewPlan(plan, movements, generation), 250);
}

async function previewPlan(plan, movements, generation) {
  if (!planSpeed) planSpeed = new PlannedSpeedPlot($('#plan-speed'));
  const shown = movements.slice(0, MAX_PREVIEWED_MOVEMENTS);
  const answers = await Promise.all(shown.map((m) => api.previewTrajectory({
    kind: 'min_jerk', from: m.from, to: m.to, duration_s: m.duration_s, ...(m.time_map ? { time_map: m.time_map } : {}),
  }).catch((err) => ({ err, m }))));
  if (generation !== previewGeneration) return;
  const failed = answers.find((a) => a.err);
  if (failed) {
    // The server names the spec's field; the therapist wrote it in an exercise.
    const where = `exercises[${failed.m.exercise}].`;
    const message = failed.err.message.replace(/^spec\./, where);
    hooks.planPreviewError = message;
    const summary = $('#plan-summary');
    summary.classList.add('bad');
    summary.textContent = `Preview: ${message}`;
    return;
  }
  shown.forEach((m, i) => { m.points = answers[i].position; });
  preview.draw({ plan, movements, currentMovement: null });
  planSpeed.show(shown.map((m, i) => ({ start_s: m.start_s, preview: answers[i] })));
  hooks.planPreviewError = null;
  hooks.planPreviews++;
  hooks.planSpeedPoints = planSpeed.points;
}

function updatePreview() {
  if (!preview) preview = new WorkspaceViews($('#plan-preview'), $('#plan-preview-side'));
  const summary = $('#plan-summary');
  const parsed = parseJsonField($('#plan-json').value, 'The plan');
  if (parsed.error) {
    summary.textContent = parsed.error;
    summary.classList.add('bad');
    preview.draw({});
    return;
  }
  const plan = parsed.value;
  const movements = previewMovements(plan);
  preview.draw({ plan, movements, currentMovement: null });
  schedulePlanPreview(plan, movements);
  const ex = Array.isArray(plan?.exercises) ? plan.exercises : [];
  // The movements carry plan time: the last one's end plus the settling rest.
  const last = movements[movements.length - 1];
  const settle = typeof ex[ex.length - 1]?.rest_s === 'number' ? ex[ex.length - 1].rest_s : 0.5;
  const seconds = last ? last.start_s + last.duration_s + settle : 0;
  const outside = [];
  ex.forEach((e, i) => (e.targets || []).forEach((t, j) => { if (!inWorkspace(t)) outside.push(`exercises[${i}].targets[${j}]`); }));
  ex.forEach((e, i) => { if (e.start && !inWorkspace(e.start)) outside.push(`exercises[${i}].start`); });
  summary.classList.toggle('bad', outside.length > 0);
  summary.textContent = `${ex.length} exercise${ex.length === 1 ? '' : 's'}, ${movements.length} movements, about ${seconds.toFixed(1)} s.`
    + (outside.length ? ` Outside the workspace: ${outside.join(', ')}.` : '');
}

function setupSessionForm() {
  const form = $('#session-form');
  let t = null;
  $('#plan-json').addEventListener('input', () => {
    clearTimeout(t); t = setTimeout(updatePreview, 200);
  });
  form.addEventListener('input', (e) => {
    const k = e.target.name;
    const slot = k && $(`[data-error-for="${k}"]`, form);
    if (slot) { slot.hidden = true; e.target.classList.remove('invalid'); e.target.removeAttribute('aria-invalid'); }
  });
  $('#reset-plan').addEventListener('click', () => { clearErrors(form); fillDemo(); });
  form.addEventListener('submit', async (e) => {
    e.preventDefault();
    clearErrors(form);
    const plan = parseJsonField($('#plan-json').value, 'The plan');
    if (plan.error) {
      showFieldError(form, { field: 'plan', message: plan.error });
      $('#plan-json').setSelectionRange(plan.at, plan.at);
      return;
    }
    const pmText = $('#patient-model-json').value.trim();
    const pm = pmText ? parseJsonField(pmText, 'The patient model') : { value: undefined };
    if (pm.error) {
      showFieldError(form, { field: 'patient_model', message: pm.error });
      $('#patient-model-json').setSelectionRange(pm.at, pm.at);
      return;
    }
    const body = { patient_id: Number(form.dataset.patientId), plan: plan.value, pacing: $('#pacing').value };
    if (pm.value !== undefined) body.patient_model = pm.value;
    const btn = $('#create-session');
    btn.disabled = true;
    try {
      const s = await api.createSession(body);
      location.hash = `#/sessions/${s.id}`;
    } catch (err) {
      showFieldError(form, err);
    } finally {
      btn.disabled = false;
    }
  });
}

// ---- session view ----------------------------------------------------------------------

async function showSession(id) {
  if (controller.id !== id && controller.isActive()) {
    const ok = window.confirm(`Session #${controller.id} is still ${controller.state}. Open session #${id} instead? `
      + 'Its controls and E-STOP will no longer be shown here (it keeps running on the server).');
    if (!ok) { location.hash = `#/sessions/${controller.id}`; return; }
  }
  showView('session');
  await controller.open(id);
  if (controller.session && (!currentPatient || currentPatient.id !== controller.session.patient_id)) {
    try { currentPatient = await api.patient(controller.session.patient_id); } catch { /* list just shows no selection */ }
    renderPatientList();
  }
}

controller.patientLookup = (id) => patients.find((p) => p.id === id) || (currentPatient && currentPatient.id === id ? currentPatient : null);

controller.onStateChange = () => {
  // keep the sessions table of the patient in view current
  if (hooks.route === 'patient' && currentPatient) loadSessions(currentPatient.id);
};

// ---- E-STOP keyboard shortcut ----------------------------------------------------------

function isTextEntry(t) {
  if (!t || !(t instanceof Element)) return false;
  if (t.isContentEditable) return true;
  if (t.tagName === 'TEXTAREA' || t.tagName === 'SELECT') return true;
  if (t.tagName === 'INPUT') return !['button', 'checkbox', 'radio', 'submit', 'reset', 'range'].includes(t.type);
  return false;
}

let swallowSpaceUp = false;
window.addEventListener('keydown', (e) => {
  if (!controller.isActive()) return;
  const isSpace = e.code === 'Space' || e.key === ' ';
  if (e.key !== 'Escape' && !isSpace) return;
  if (isSpace && isTextEntry(e.target)) return; // typing a space in a field is not an E-STOP
  e.preventDefault();
  e.stopPropagation();
  if (isSpace) swallowSpaceUp = true; // a focused button must not also be "clicked" on keyup
  if (!e.repeat) controller.estop('keyboard');
}, true);
window.addEventListener('keyup', (e) => {
  if (swallowSpaceUp && (e.code === 'Space' || e.key === ' ')) { e.preventDefault(); e.stopPropagation(); swallowSpaceUp = false; }
}, true);

// ---- routing ---------------------------------------------------------------------------

async function route() {
  if (!user) { showLogin($('#login-reason').textContent); return; }
  const h = location.hash.replace(/^#/, '') || '/';
  let m;
  if (h === '/patients/new') {
    showView('new-patient');
    currentPatient = null; renderPatientList();
    clearErrors($('#patient-form'));
    $('#pf-display-name').focus();
  } else if ((m = /^\/patients\/(\d+)\/new-session$/.exec(h))) {
    await showNewSession(Number(m[1]));
  } else if ((m = /^\/patients\/(\d+)$/.exec(h))) {
    await showPatient(Number(m[1]));
  } else if ((m = /^\/sessions\/(\d+)$/.exec(h))) {
    await showSession(Number(m[1]));
  } else {
    showView('welcome');
    currentPatient = null; renderPatientList();
  }
}

window.addEventListener('hashchange', route);
window.addEventListener('resize', () => { controller.invalidate(); if (hooks.route === 'new-session') updatePreview(); });
window.addEventListener('beforeunload', (e) => {
  if (ACTIVE_STATES.has(controller.state)) { e.preventDefault(); e.returnValue = ''; }
});

setupLogin();
setupPatientForm();
setupSessionForm();
try {
  setUser((await api.me()).user);
  await loadPatients();
} catch (err) {
  if (err.status !== 401) setServerStatus(`Server unreachable: ${err.message}`, true);
}
await route();
hooks.ready = true;
