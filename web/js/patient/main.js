// The patient's screen, /patient: what the patient sitting at the robot sees. No therapist
// controls and nothing about the patient but a first name.
//   /patient?code=ABC234  joins the session whose code the therapist's screen shows:
//     POST /api/displays/exchange {"code"} → {session_id, display_id, websocket, expires_at,
//     first_name} (and an HttpOnly cookie), then GET /api/sessions/{id}/display → {session_id,
//     state, first_name, affected_side, plan, trials_total, websocket}, then the WebSocket at
//     `websocket` (the therapist's socket's frames), which also takes the person's input frames;
//   /patient             the code form (or the session this tab joined before, by its cookie);
//   /patient?demo=1      the demo: a scripted plan and hand, all in the page (&scene=KIND for
//                        one kind of exercise, &side=left mirrored);
//   &debug=1             a frames-per-second counter.
// window.__patientScreen: counters for the browser tests (tests/browser/patient_screen.test.mjs).
import { TERMINAL_STATES } from '../dom.js';
import { Coach } from './coach.js';
import { ballAt } from './plan_movements.js';
import { DemoServer, DEMO_SCENES } from './demo.js';
import { InputControl } from './input.js';
import { createLinkHost } from './link_host.js';
import { Sound } from './sound.js';

const $ = (id) => document.getElementById(id);
const params = new URLSearchParams(location.search);
const DEBUG = params.get('debug') === '1';
const STORE_KEY = 'bead.patientScreen';
const RECHECK_MS = 5000; // while the socket is down: is the display still allowed?
const LINK_NOTICE_MS = 2000; // a short drop is not worth a word

const hook = {
  mode: 'starting', ready: false, fps: 0, frames: 0, state: null, trial: -1, mirrored: false,
  lastFeedback: null, feedbacks: { success: 0, retry: 0 }, overlay: null, overlaysSeen: {},
  inputsSent: 0, lastForce: [0, 0, 0], inputSource: 'none', serverErrors: 0, socket: 'closed',
  renders: 0, renderScale: 1, renderMs: 0, targets: [], progress: '', joinError: null, webgl: true, sound: false,
  linkThread: null,
};
window.__patientScreen = hook;

const reducedMotion = window.matchMedia?.('(prefers-reduced-motion: reduce)').matches ?? false;

// ---- joining ------------------------------------------------------------------------------

const JOIN_MESSAGES = {
  bad: 'That code did not work. Check the code on the therapist’s screen and type it again.',
  busy: 'Too many tries. Wait a moment, then type the code again.',
  offline: 'This screen cannot reach the Bead server. Check the network, then try again.',
  ended: 'This screen was disconnected. Type the new code from the therapist’s screen.',
};

class HttpError extends Error {
  constructor(status, body) {
    super(body?.error?.message || `HTTP ${status}`);
    this.status = status;
    this.code = body?.error?.code;
  }
}

async function request(method, path, body) {
  const res = await fetch(path, {
    method,
    credentials: 'same-origin',
    headers: body === undefined ? { Accept: 'application/json' } : { 'Content-Type': 'application/json', Accept: 'application/json' },
    body: body === undefined ? undefined : JSON.stringify(body),
  });
  let data = null;
  try { data = await res.json(); } catch { data = null; }
  if (!res.ok) throw new HttpError(res.status, data);
  return data;
}

function joinMessageFor(err) {
  if (!(err instanceof HttpError)) return JOIN_MESSAGES.offline;
  if (err.status === 429) return JOIN_MESSAGES.busy;
  if (err.status >= 500) return JOIN_MESSAGES.offline;
  return JOIN_MESSAGES.bad;
}

const codeBoxes = () => [...document.querySelectorAll('.code-box')];
const CODE_CHAR = /[A-Z0-9]/;

function showJoin(message) {
  hook.mode = 'join';
  hook.joinError = message || null;
  $('stage').hidden = true;
  $('join').hidden = false;
  const err = $('join-error');
  err.textContent = message || '';
  err.hidden = !message;
  for (const box of codeBoxes()) box.value = '';
  $('join-submit').disabled = false;
  codeBoxes()[0].focus();
  hook.ready = true;
}

function setupJoinForm() {
  const boxes = codeBoxes();
  const code = () => boxes.map((b) => b.value).join('');
  const fill = (text, from) => {
    const chars = [...text.toUpperCase()].filter((c) => CODE_CHAR.test(c));
    let i = from;
    for (const c of chars) { if (i >= boxes.length) break; boxes[i++].value = c; }
    boxes[Math.min(i, boxes.length - 1)].focus();
    if (code().length === boxes.length) $('join-form').requestSubmit();
  };
  boxes.forEach((box, i) => {
    box.addEventListener('input', () => {
      const text = box.value;
      box.value = '';
      fill(text, i);
    });
    box.addEventListener('keydown', (e) => {
      if (e.key === 'Backspace' && !box.value && i > 0) { boxes[i - 1].value = ''; boxes[i - 1].focus(); e.preventDefault(); }
      if (e.key === 'ArrowLeft' && i > 0) { boxes[i - 1].focus(); e.preventDefault(); }
      if (e.key === 'ArrowRight' && i + 1 < boxes.length) { boxes[i + 1].focus(); e.preventDefault(); }
    });
    box.addEventListener('paste', (e) => {
      e.preventDefault();
      fill(e.clipboardData?.getData('text') || '', i);
    });
    box.addEventListener('focus', () => box.select());
  });
  $('join-form').addEventListener('submit', (e) => {
    e.preventDefault();
    const c = code();
    if (c.length !== boxes.length) {
      showJoin('Type all 6 letters and digits of the code.');
      fill(c, 0);
      return;
    }
    join(c);
  });
}

async function join(code) {
  $('join-submit').disabled = true;
  let ex;
  try {
    ex = await request('POST', '/api/displays/exchange', { code });
  } catch (err) {
    console.info('patient screen: the code was not taken:', err.message);
    showJoin(joinMessageFor(err));
    return;
  }
  // The code is used up: keep it out of the address (a reload goes on by the cookie).
  const url = new URL(location.href);
  url.searchParams.delete('code');
  history.replaceState(null, '', url.pathname + url.search);
  openSession(ex.session_id, ex);
}

async function openSession(sessionId, exchange = {}) {
  let display;
  try {
    display = await request('GET', `/api/sessions/${encodeURIComponent(sessionId)}/display`);
  } catch (err) {
    console.info('patient screen: the session cannot be shown:', err.message);
    sessionStorage.removeItem(STORE_KEY);
    showJoin(err instanceof HttpError && err.status < 500 ? (exchange.session_id ? JOIN_MESSAGES.bad : null) : JOIN_MESSAGES.offline);
    return;
  }
  const websocket = display.websocket || exchange.websocket || `/ws/sessions/${sessionId}`;
  sessionStorage.setItem(STORE_KEY, JSON.stringify({ session_id: sessionId, websocket }));
  startStage({ display: { first_name: exchange.first_name, ...display }, websocket, sessionId });
}

function socketUrl(path) {
  if (/^wss?:\/\//.test(path)) return path;
  const p = path.startsWith('/') ? path : `/${path}`;
  return `${location.protocol === 'https:' ? 'wss' : 'ws'}://${location.host}${p}`;
}

// ---- the exercise screen ------------------------------------------------------------------

/**
 * The link to the session (its socket or the demo) and the input sender, in a module worker so
 * that neither waits for the page's drawing; in the page itself if no worker can be made.
 * on: {frame(m), status(s), sent(count, last)}. Returns {post(command)} (link_host.js).
 */
function makeLink(on) {
  const handle = (m) => {
    if (m.type === 'frame') on.frame(m.frame);
    else if (m.type === 'status') on.status(m.status);
    else if (m.type === 'sent') on.sent(m.count, m.last);
  };
  const sent = [];
  let post = null;
  let heard = false;
  const inPage = () => {
    const host = createLinkHost(handle);
    post = host;
    hook.linkThread = 'page';
    for (const m of sent) host(m);
  };
  try {
    const worker = new Worker(new URL('./link_worker.js', import.meta.url), { type: 'module' });
    worker.onmessage = (e) => { heard = true; handle(e.data); };
    worker.onerror = (e) => {
      // A worker that did not load: the link runs in the page (after what was asked of it).
      if (heard) return;
      console.warn('patient screen: no link worker, the link runs in the page:', e.message);
      worker.terminate();
      inPage();
    };
    post = (m) => worker.postMessage(m);
    hook.linkThread = 'worker';
  } catch (err) {
    console.warn('patient screen: no link worker:', err);
    inPage();
  }
  return {
    post(m) {
      if (hook.linkThread === 'worker' && !heard && (m.cmd === 'open' || m.cmd === 'demo')) sent.push(m);
      post(m);
    },
  };
}

let stage = null;

async function startStage({ display, websocket, sessionId, demo }) {
  hook.mode = demo ? 'demo' : 'live';
  $('join').hidden = true;
  $('stage').hidden = false;
  const coach = new Coach();
  coach.setDisplay(display);
  let room = null;
  try {
    const { Room, webglAvailable } = await import('./room.js');
    if (webglAvailable()) room = new Room($('room'), { reducedMotion });
  } catch (err) {
    console.warn('patient screen: no 3D room:', err);
  }
  hook.webgl = !!room;
  stage = { coach, room, link: null, linkOpen: false, sessionId, lastLive: 0, recheckAt: 0, prev: {}, ended: false };

  const errorsSeen = new Map();
  const onFrame = (m) => {
    if (m?.type === 'error') {
      // Not the patient's business (input not taken, say): the console only, once a minute a code.
      hook.serverErrors++;
      if (m.code === 'conflict' && hook.mode === 'live') {
        // Another screen took this session's input: step back (no reconnecting over it) until asked.
        $('elsewhere').hidden = false;
        stage.link.post({ cmd: 'close' });
        hook.socket = 'elsewhere';
      }
      const at = errorsSeen.get(m.code);
      if (at === undefined || performance.now() - at > 60_000) {
        errorsSeen.set(m.code, performance.now());
        console.warn(`patient screen: the server answered ${m.code}: ${m.message}`);
      }
      return;
    }
    coach.onMessage(m, performance.now() / 1000);
  };
  const onStatus = (st) => {
    stage.linkOpen = st === 'live';
    if (!$('elsewhere').hidden) return;
    hook.socket = st;
    if (st === 'live') stage.lastLive = 0;
    else if (!stage.lastLive) stage.lastLive = performance.now();
  };
  stage.link = makeLink({
    frame: onFrame,
    status: onStatus,
    sent: (count, last) => { hook.inputsSent = count; hook.lastForce = last; hook.inputSource = stage.input?.source ?? 'none'; },
  });
  if (demo) {
    stage.link.post({ cmd: 'demo', demo });
  } else {
    const connect = () => {
      $('elsewhere').hidden = true;
      stage.lastLive = 0;
      stage.link.post({ cmd: 'open', url: socketUrl(websocket) });
    };
    $('show-here').addEventListener('click', connect);
    connect();
  }

  const input = new InputControl({
    surface: $('room'),
    pick: (cx, cy, z) => room?.pick(cx, cy, z) ?? null,
    hand: () => {
      const s = coach.timeline.out;
      if (!s.has) return null;
      return [s.hand[0], coach.mirrored ? -s.hand[1] : s.hand[1], s.hand[2]];
    },
    mirrored: () => coach.mirrored,
    enabled: () => stage.linkOpen && (coach.state === 'running' || coach.state === 'paused'),
    sink: (force, active) => stage.link.post({ cmd: 'input', force, active }),
  });
  input.start();
  stage.input = input;

  const sound = new Sound();
  const soundButton = $('sound');
  soundButton.addEventListener('click', () => {
    sound.set(!sound.on);
    hook.sound = sound.on;
    soundButton.setAttribute('aria-pressed', String(sound.on));
    soundButton.textContent = sound.on ? 'Sound on' : 'Sound off';
    if (sound.on) sound.play('tick');
  });
  stage.sound = sound;

  $('fps').hidden = !DEBUG;
  hook.ready = true;
  requestAnimationFrame(frame);
}

/**
 * The room for a plan: the table's height (its lowest point, so targets lie on the table and
 * raised ones stand on a block) and the box of its points the camera must show.
 */
function layoutFor(coach) {
  if (stage.layoutOf === coach.movements && stage.layout) return stage.layout;
  const box = { x0: Infinity, x1: -Infinity, y0: Infinity, y1: -Infinity, z0: Infinity, z1: -Infinity };
  for (const m of coach.movements || []) {
    for (const p of [m.from, m.to, ...(m.targets || [])]) {
      if (!Array.isArray(p)) continue;
      box.x0 = Math.min(box.x0, p[0]); box.x1 = Math.max(box.x1, p[0]);
      box.y0 = Math.min(box.y0, p[1]); box.y1 = Math.max(box.y1, p[1]);
      box.z0 = Math.min(box.z0, p[2]); box.z1 = Math.max(box.z1, p[2]);
    }
  }
  // An intercept's ball comes down steeply: the view reaches up to where it is 0.2 s before it
  // is met (at most 32 cm above the table), so it is seen coming.
  for (const m of coach.movements || []) {
    if (m.launch && Number.isFinite(m.intercept_s)) box.z1 = Math.max(box.z1, Math.min(box.z0 + 0.32, ballAt(m.launch, Math.max(0, m.intercept_s - 0.2))[2]));
  }
  if (!Number.isFinite(box.x0)) Object.assign(box, { x0: -0.05, x1: 0.15, y0: -0.12, y1: 0.12, z0: 0, z1: 0 });
  // At least 24 cm across and 15 cm deep, centred on what is there.
  const grow = (a, b, min) => { const c = (a + b) / 2; const half = Math.max(min / 2, (b - a) / 2); return [c - half, c + half]; };
  [box.x0, box.x1] = grow(box.x0, box.x1, 0.15);
  [box.y0, box.y1] = grow(box.y0, box.y1, 0.24);
  stage.layoutOf = coach.movements;
  stage.layout = { tableZ: Math.max(-0.2, box.z0) - 0.012, box };
  return stage.layout;
}

let fpsFrames = 0;
let fpsSince = 0;
let slowSeconds = 0;
let fastSeconds = 0;
let hookFrame = 0;
let renderMs = 0;

function frame(ms) {
  requestAnimationFrame(frame);
  const { coach, room, sound, prev } = stage;
  const now = ms / 1000;
  const v = coach.view(now);

  if (room) {
    const layout = layoutFor(coach);
    room.setTable(layout.tableZ, coach.mirrored);
    room.setFocus(layout.box);
    room.update(v, now);
    const r0 = performance.now();
    room.render();
    renderMs += performance.now() - r0;
    hook.renders = room.renders;
  }
  showHud(v, prev, sound);
  stage.input.update(); // the pointer's spring follows the hand; the gamepad is polled

  // Frames per second; a software renderer that cannot keep up draws fewer pixels.
  fpsFrames++;
  if (!fpsSince) fpsSince = ms;
  if (ms - fpsSince >= 1000) {
    hook.fps = Math.round((fpsFrames * 1000) / (ms - fpsSince));
    hook.renderMs = Math.round((renderMs / Math.max(1, fpsFrames)) * 10) / 10;
    renderMs = 0;
    fpsFrames = 0;
    fpsSince = ms;
    if (room && !document.hidden && ms > 4000) {
      slowSeconds = hook.fps < 40 ? slowSeconds + 1 : 0;
      fastSeconds = hook.fps >= 57 ? fastSeconds + 1 : 0;
      if (slowSeconds >= 2 && room.scale > 0.5) {
        room.setScale(Math.max(0.5, room.scale * 0.8));
        slowSeconds = 0;
      } else if (fastSeconds >= 5 && room.scale < 1) {
        room.setScale(Math.min(1, room.scale * 1.15)); // fast again for a while: sharper
        fastSeconds = 0;
      }
      hook.renderScale = Math.round(room.pixelShare * 100) / 100;
    }
    if (DEBUG) $('fps').textContent = `${hook.fps} fps · ${hook.renderScale.toFixed(2)}× pixels`;
  }

  hook.frames = coach.frames;
  hook.state = coach.state;
  hook.trial = v.trial;
  hook.mirrored = coach.mirrored;
  hook.progress = v.progress.label;
  if (room && ++hookFrame % 6 === 0) {
    hook.targets = v.targets.map((t) => ({ kind: t.kind, p: t.p, screen: room.project(t.p) }));
    hook.hand = v.sample.has ? { p: [...v.sample.hand], screen: room.project(v.sample.hand) } : null;
  }
  hook.ball = v.ball ? [...v.ball] : null;
  hook.ballScreen = v.ball && room ? room.project(v.ball) : null;
  watchLink(now);
}

function showHud(v, prev, sound) {
  const coach = stage.coach;
  const greeting = coach.firstName ? `Hello, ${coach.firstName}` : 'Hello';
  if (prev.greeting !== greeting) { $('greeting').textContent = greeting; prev.greeting = greeting; }
  const p = v.progress;
  if (prev.progress !== p.label) {
    $('progress-label').textContent = p.label;
    $('progress-bar').hidden = !p.total;
    prev.progress = p.label;
  }
  const pct = Math.round(p.done * 100);
  if (prev.pct !== pct) {
    $('progress-fill').style.width = `${pct}%`;
    $('progress-bar').setAttribute('aria-valuenow', String(pct));
    prev.pct = pct;
  }

  const msg = $('message');
  const key = `${v.overlay}|${v.big}|${v.small}`;
  if (prev.key !== key) {
    msg.dataset.kind = v.overlay;
    $('message-big').textContent = v.big;
    $('message-small').textContent = v.small;
    if (!reducedMotion && v.overlay !== 'none') {
      msg.classList.remove('pop');
      void msg.offsetWidth; // restart the animation
      msg.classList.add('pop');
    }
    if (v.overlay !== prev.overlay) {
      hook.overlaysSeen[v.overlay] = (hook.overlaysSeen[v.overlay] || 0) + 1;
      if (v.overlay === 'success' || v.overlay === 'retry') {
        hook.lastFeedback = v.overlay;
        hook.feedbacks[v.overlay]++;
      }
    }
    // Sounds (when on): each count, Go, the verdicts, the end.
    if (v.overlay === 'countdown') sound.play('tick');
    else if (v.overlay !== prev.overlay && ['go', 'success', 'retry', 'end'].includes(v.overlay)) sound.play(v.overlay);
    prev.key = key;
    prev.overlay = v.overlay;
  }
  hook.overlay = v.overlay;
  const restBar = $('rest-bar');
  const resting = v.overlay === 'rest' && v.movement;
  restBar.hidden = !resting;
  if (resting) {
    // A transform, not a width: the card is not painted again on each frame.
    const rest = v.movement.rest_s || 1;
    const share = Math.round(200 * Math.min(1, Math.max(0, 1 - v.countdownLeft / rest))) / 200;
    if (prev.restShare !== share) { $('rest-fill').style.transform = `scaleX(${share})`; prev.restShare = share; }
  }
  if (prev.instruction !== v.instruction) {
    const ins = $('instruction');
    ins.textContent = v.instruction;
    ins.hidden = !v.instruction;
    prev.instruction = v.instruction;
  }
}

/** While the socket is down: say so (after a moment), and ask whether the display still may. */
function watchLink(now) {
  const s = stage;
  if (hook.mode !== 'live' || s.ended || hook.socket === 'elsewhere') return;
  if (TERMINAL_STATES.has(s.coach.state)) {
    // The session is over: the end screen stays; the link and the input close a moment later.
    s.ended = true;
    sessionStorage.removeItem(STORE_KEY);
    $('link-status').hidden = true;
    setTimeout(() => { s.input?.stop(); s.link.post({ cmd: 'close' }); }, 3000);
    return;
  }
  const down = s.lastLive ? performance.now() - s.lastLive : 0;
  const notice = down > LINK_NOTICE_MS && !TERMINAL_STATES.has(s.coach.state);
  if (s.prev.linkNotice !== notice) { $('link-status').hidden = !notice; s.prev.linkNotice = notice; }
  if (!down || performance.now() < s.recheckAt) return;
  s.recheckAt = performance.now() + RECHECK_MS;
  request('GET', `/api/sessions/${encodeURIComponent(s.sessionId)}/display`).then((d) => {
    s.coach.setDisplay(d);
  }).catch((err) => {
    if (err instanceof HttpError && [401, 403, 404].includes(err.status)) {
      s.ended = true;
      s.input?.stop();
      s.link.post({ cmd: 'close' });
      sessionStorage.removeItem(STORE_KEY);
      showJoin(JOIN_MESSAGES.ended);
    }
  });
  void now;
}

// ---- start --------------------------------------------------------------------------------

function main() {
  setupJoinForm();
  if (params.get('demo') === '1') {
    const scene = DEMO_SCENES.includes(params.get('scene')) ? params.get('scene') : '';
    const side = params.get('side') === 'left' ? 'left' : 'right';
    const demoServer = new DemoServer({ scene, side, onMessage: () => {} });
    startStage({ display: demoServer.display(), demo: { scene, side } });
    return;
  }
  const code = (params.get('code') || '').toUpperCase().replace(/[^A-Z0-9]/g, '');
  if (code.length === 6) { join(code); return; }
  if (params.has('code')) { showJoin(JOIN_MESSAGES.bad); return; }
  let saved = null;
  try { saved = JSON.parse(sessionStorage.getItem(STORE_KEY) || 'null'); } catch { saved = null; }
  if (saved?.session_id !== undefined && saved?.session_id !== null) openSession(saved.session_id, { websocket: saved.websocket });
  else showJoin(null);
}

main();
