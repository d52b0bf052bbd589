// Bead dashboard: login, hash routes, and the E-STOP keyboard shortcut (F9); the pages live in
// patients_view.js, new_session_view.js and session_controller.js.
//   #/                         welcome
//   #/patients/new             new patient form
//   #/patients/{id}            patient with their sessions and progress
//   #/patients/{id}/edit       edit the patient
//   #/patients/{id}/new-session  plan a session (plan builder, demo plan prefilled)
//   #/sessions/{id}            session controls and live view
import { api } from './api.js';
import { $, $$, locateJsonPath, ACTIVE_STATES, STATE_LABELS } from './dom.js';
import { SessionController } from './session_controller.js';
import { PatientsView } from './patients_view.js';
import { NewSessionView } from './new_session_view.js';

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
  planWarnings: 0,       // warnings of the last preview (places beyond the patient's reach)
  presetsListed: 0,      // exercise presets shown on the new-session page
  calibrations: 0,       // reach calibrations of the patient shown
  planSpeedPoints: 0,    // points of the planned speed plot
  planPreviewError: null,
  planMovements: 0,      // movements of the last previewed plan
  planFieldError: null,  // the field the last preview error named ('' when none), null when fine
  planSceneRenders: 0,   // 3D renders of the plan preview
  savedPlans: 0,         // saved plans of the patient on the new-session page
  patientsListed: 0,     // patients in the sidebar list
  progressCharts: 0,     // progress charts drawn on the patient page
  sceneRenders: 0,       // 3D renders of the live view
  trailPoints: 0,        // points of the hand's path so far in the 3D view
  fps: 0,                // animation frames per second, over the last second
  renderMsMax: 0,        // the longest frame's drawing time over the last second (ms)
  ball: null,            // the ball's drawn position during an intercept trial
  connectionLost: false, // the live link is down while the session runs
  reviewTrial: null,     // the trial shown in the session review
  reviewPoints: 0,       // recorded samples of that trial drawn
  plotMarks: 0,          // changes of assistance or stiffness marked in the live plots
  calibrationSaved: null, // the id of the reach calibration the session page saved
});

const controller = new SessionController(hooks);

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

const newSession = new NewSessionView(hooks, { clearErrors, showFieldError });
// "Calibrate reach": the robot's calibration exercise opened on the new-session page, for a
// patient who moves (the simulated one at full strength; a person at the patient screen instead).
async function calibrate(patientId) {
  try {
    const { plan } = await api.calibrationPlan();
    newSession.startWith(plan, { strength: 1, seed: 1 });
    location.hash = `#/patients/${patientId}/new-session`;
  } catch (err) {
    setServerStatus(`Could not load the calibration exercise: ${err.message}`, true);
  }
}
const patientsView = new PatientsView({ hooks, showView, clearErrors, showFieldError, setServerStatus, calibrate });

async function showNewSession(patientId) {
  showView('new-session');
  let p = patientsView.find(patientId);
  try {
    p = await api.patient(patientId);
  } catch (err) {
    if (!p) p = { id: patientId, display_name: `patient ${patientId}` };
  }
  patientsView.select(p);
  await newSession.show(p);
}

// Pages that draw (the plan preview's 3D view) draw once per animation frame, when shown.
(function frame() {
  if (hooks.route === 'new-session') newSession.render();
  requestAnimationFrame(frame);
})();

// ---- login -----------------------------------------------------------------------------

let user = null; // {id, username, role} once logged in

function showLogin(reason) {
  user = null;
  hooks.user = null;
  document.body.dataset.auth = 'out';
  $('#user-area').hidden = true;
  patientsView.reset();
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

/**
 * Logging out while the open session runs: stop it first, keep it running, or stay. Resolves
 * true to log out (after a stop the server confirmed), false to stay logged in.
 */
function confirmLogoutWhileActive() {
  const dialog = $('#logout-dialog');
  const error = $('#logout-dialog-error');
  const who = controller.patient ? ` for ${controller.patient.display_name}` : '';
  $('#logout-dialog-text').textContent = `Session #${controller.id}${who} is ${STATE_LABELS[controller.state].toLowerCase()} `
    + 'on the robot. After you log out, this screen can no longer pause, stop or E-STOP it.';
  error.hidden = true;
  return new Promise((resolve) => {
    const done = (result) => {
      dialog.removeEventListener('click', onClick);
      dialog.removeEventListener('cancel', onCancel);
      dialog.close();
      resolve(result);
    };
    const onCancel = (e) => { e.preventDefault(); done(false); };
    const onClick = async (e) => {
      const choice = e.target.closest('button')?.dataset.choice;
      if (!choice) return;
      if (choice === 'cancel') { done(false); return; }
      if (choice === 'leave') { done(true); return; }
      for (const b of $$('button', dialog)) b.disabled = true;
      const stopped = await controller.stopSession();
      for (const b of $$('button', dialog)) b.disabled = false;
      if (stopped.ok) { done(true); return; }
      error.textContent = `The session could not be stopped: ${stopped.message.replace(/\.?$/, '.')} You are still logged in; `
        + 'use the E-STOP or the robot\u2019s hardware stop.';
      error.hidden = false;
    };
    dialog.addEventListener('click', onClick);
    dialog.addEventListener('cancel', onCancel);
    dialog.showModal();
    $('[data-choice="stop"]', dialog).focus();
  });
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
      await patientsView.load();
      await route();
    } catch (err) {
      showFieldError(form, err);
    } finally {
      submit.disabled = false;
    }
  });
  $('#logout').addEventListener('click', async () => {
    if (controller.isActive() && !(await confirmLogoutWhileActive())) return;
    try { await api.logout(); } catch { /* logged out locally either way */ }
    // Nothing on screen may look as if it still controlled the robot.
    controller.reset(null);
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

// ---- session view ----------------------------------------------------------------------

async function showSession(id) {
  if (controller.id !== id && controller.isActive()) {
    const ok = window.confirm(`Session #${controller.id} is still ${controller.state}. Open session #${id} instead? `
      + 'Its controls and E-STOP will no longer be shown here (it keeps running on the server).');
    if (!ok) { location.hash = `#/sessions/${controller.id}`; return; }
  }
  showView('session');
  await controller.open(id);
  if (controller.session && patientsView.current?.id !== controller.session.patient_id) {
    try { patientsView.select(await api.patient(controller.session.patient_id)); } catch { /* list just shows no selection */ }
  }
}

controller.patientLookup = (id) => patientsView.find(id);

controller.onStateChange = () => {
  // keep the sessions table of the patient in view current
  if (hooks.route === 'patient' && patientsView.current) patientsView.loadSessions(patientsView.current.id);
};

// ---- E-STOP keyboard shortcut ----------------------------------------------------------

// F9: a key no control, text field or dialog of the page uses, so it can stop the robot from
// anywhere (Space and Escape keep their usual meaning on buttons, fields and dialogs).
const ESTOP_KEY = 'F9';
window.addEventListener('keydown', (e) => {
  if (e.key !== ESTOP_KEY || !controller.isActive()) return;
  e.preventDefault();
  e.stopPropagation();
  if (!e.repeat) controller.estop('keyboard');
}, true);

// ---- routing ---------------------------------------------------------------------------

async function route() {
  if (!user) { showLogin($('#login-reason').textContent); return; }
  const h = location.hash.replace(/^#/, '') || '/';
  let m;
  if (h === '/patients/new') {
    await patientsView.showForm(null);
  } else if ((m = /^\/patients\/(\d+)\/edit$/.exec(h))) {
    await patientsView.showForm(Number(m[1]));
  } else if ((m = /^\/patients\/(\d+)\/new-session$/.exec(h))) {
    await showNewSession(Number(m[1]));
  } else if ((m = /^\/patients\/(\d+)$/.exec(h))) {
    await patientsView.show(Number(m[1]));
  } else if ((m = /^\/sessions\/(\d+)$/.exec(h))) {
    await showSession(Number(m[1]));
  } else {
    showView('welcome');
    patientsView.select(null);
  }
}

window.addEventListener('hashchange', route);
// The skip link leads into the page shown: on the new-session page to the plan builder's first
// field (the hash routes leave no anchor to jump to, so the focus is moved here).
$('#skip-link').addEventListener('click', (e) => {
  e.preventDefault();
  const target = (hooks.route === 'new-session' && $('#plan-builder input, #plan-builder select')) || $('#main');
  target.focus();
});
window.addEventListener('resize', () => { controller.invalidate(); if (hooks.route === 'new-session') newSession.resize(); });
window.addEventListener('beforeunload', (e) => {
  if (ACTIVE_STATES.has(controller.state)) { e.preventDefault(); e.returnValue = ''; }
});

setupLogin();
try {
  setUser((await api.me()).user);
  await patientsView.load();
} catch (err) {
  if (err.status !== 401) setServerStatus(`Server unreachable: ${err.message}`, true);
}
await route();
hooks.ready = true;
