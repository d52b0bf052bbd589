// The patient's screen, /patient, in the browser against the real server (which serves the page
// with its own Content-Security-Policy):
// - the demo (?demo=1, all in the page): the room drawn (pixels on the canvas), the frames per
//   second over 10 s printed (not asserted), the countdown, "Go!", "Well done!" and "Try again"
//   on the scripted trials, a left-affected arm mirrored (targets and the keys' forces), the keys
//   sending input frames at 100 Hz and stopping on blur, screenshots of a point-to-point, an
//   up-and-over, a fork, a superposition and an intercept scene;
// - sizes: 1920×1080, 1280×720 and a 768×1024 tablet without horizontal overflow, messages at
//   least 32 px, axe-core (WCAG 2.1 A/AA) with no serious or critical violation, the code form
//   too;
// - joining: the code form without a code; a code the server refuses said in words;
// - the API as the page uses it, with the server's side faked in the browser (page.route and
//   routeWebSocket): exchange, display, the socket's hello/state/telemetry/trial frames, input
//   frames answered by error frames (nothing shown), a dropped socket reconnected, pause and end;
// - against the server's own patient screens when this bead has them (POST
//   /api/sessions/{id}/displays; skipped otherwise): the code joins, the session runs on screen.
//   BEAD_BIN=build/bead BEAD_WEB=$PWD/web BEAD_ARTIFACTS=/tmp/bead-art node --test tests/browser/patient_screen.test.mjs
// Screenshots: patient-*.png in $BEAD_ARTIFACTS.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import crypto from 'node:crypto';
import fs from 'node:fs';
import http from 'node:http';
import { createRequire } from 'node:module';
import path from 'node:path';

import {
  WEB, startServer, launchBrowser, apiAs, watchPage, axeViolations, horizontalOverflow, artifact,
} from './lib/harness.mjs';

let server;
let browser;

before(async () => {
  server = await startServer();
  browser = await launchBrowser();
});

after(async () => {
  if (browser) await browser.close().catch(() => {});
  if (server) await server.stop();
});

/** page.waitForFunction, saying what it waited for and what the screen's hook held. */
async function waitScreen(page, what, fn, arg, timeout = 20_000) {
  try {
    await page.waitForFunction(fn, arg, { timeout, polling: 50 });
  } catch (err) {
    const h = await page.evaluate(() => JSON.stringify({ ...window.__patientScreen, targets: undefined })).catch(() => 'unavailable');
    const shown = await page.evaluate(() => `${document.querySelector('#message')?.dataset.kind}: ${document.querySelector('#message')?.textContent?.trim()}`).catch(() => '');
    throw new Error(`timed out after ${timeout / 1000} s waiting for ${what}\n  __patientScreen = ${h}\n  message: ${shown}\n  (${err.message.split('\n')[0]})`);
  }
}

/** Polls fn (in node) until it holds. */
async function until(what, fn, timeout = 10_000) {
  const end = Date.now() + timeout;
  while (!(await fn())) {
    if (Date.now() > end) throw new Error(`timed out after ${timeout / 1000} s waiting for ${what}`);
    await new Promise((r) => setTimeout(r, 50));
  }
}

const screen = (page) => page.evaluate(() => ({ ...window.__patientScreen }));

async function open(size, query) {
  const context = await browser.newContext({ viewport: { width: size[0], height: size[1] } });
  await context.addInitScript(() => {
    window.__cspViolations = [];
    document.addEventListener('securitypolicyviolation', (e) => window.__cspViolations.push(`${e.violatedDirective} ${e.blockedURI || '(inline)'}`));
  });
  const page = await context.newPage();
  const watch = watchPage(page);
  const response = await page.goto(`${server.baseUrl}/patient${query}`);
  return { context, page, watch, response };
}

/** The canvas's pixels, read in the frame after the page drew (before the buffer is cleared). */
function canvasPixels(page) {
  return page.evaluate(() => new Promise((resolve) => requestAnimationFrame(() => {
    const c = document.querySelector('#room canvas');
    if (!c) { resolve(null); return; }
    const t = document.createElement('canvas');
    t.width = 96; t.height = 54;
    const g = t.getContext('2d');
    g.drawImage(c, 0, 0, 96, 54);
    const d = g.getImageData(0, 0, 96, 54).data;
    const colours = new Set();
    let bright = 0;
    for (let i = 0; i < d.length; i += 4) {
      colours.add(((d[i] >> 4) << 8) | ((d[i + 1] >> 4) << 4) | (d[i + 2] >> 4));
      if (d[i] + d[i + 1] + d[i + 2] > 300) bright++;
    }
    resolve({ colours: colours.size, bright, width: c.width, height: c.height });
  })));
}

/** The smallest font size (px) of the screen's visible text. */
function smallestText(page, selectors) {
  return page.evaluate((sels) => {
    let min = Infinity;
    let which = null;
    for (const n of document.querySelectorAll(sels)) {
      if (!n.getClientRects().length || !n.textContent.trim() || n.closest('[hidden]')) continue;
      const size = parseFloat(getComputedStyle(n).fontSize);
      if (size < min) { min = size; which = `${n.id || n.className}: "${n.textContent.trim().slice(0, 30)}"`; }
    }
    return { min, which };
  }, selectors);
}

const MESSAGE_TEXT = '#greeting, #progress-label, #sound, #message-big, #message-small, #instruction, #link-status';

/** Waits until trial `index` is drawn with no message over it; then `settle` ms more. */
async function midMovement(page, index, settle) {
  await waitScreen(page, `trial ${index} under way`, (i) => window.__patientScreen.trial === i && window.__patientScreen.overlay === 'none', index, 30_000);
  if (settle) await page.waitForTimeout(settle);
}

test('demo: the room is drawn, the fps measured, the countdown and both verdicts shown', { timeout: 120_000 }, async () => {
  const { context, page, watch, response } = await open([1280, 720], '?demo=1&scene=point_to_point&debug=1');
  try {
    const csp = response.headers()['content-security-policy'] || '';
    const html = fs.readFileSync(path.join(WEB, 'patient.html'), 'utf8');
    const importMap = /<script type="importmap">([\s\S]*?)<\/script>/.exec(html)[1];
    const hash = `'sha256-${crypto.createHash('sha256').update(importMap).digest('base64')}'`;
    assert.ok(csp.includes(`script-src 'self' ${hash}`), `the page's policy allows its import map by hash (${csp})`);
    assert.ok(csp.includes("frame-ancestors 'none'"), 'nothing may frame the patient screen');

    await waitScreen(page, 'the demo drawing', () => window.__patientScreen.mode === 'demo' && window.__patientScreen.renders > 10);
    assert.equal((await screen(page)).webgl, true, 'WebGL is there');
    await waitScreen(page, 'the hello', () => window.__patientScreen.overlay === 'waiting');
    assert.match(await page.textContent('#message-big'), /Hello, Alex!/);
    assert.match(await page.textContent('#greeting'), /Hello, Alex/);

    // The countdown and Go: the numbers 3, 2, 1 in turn.
    const counts = new Set();
    const t0 = Date.now();
    while (Date.now() - t0 < 20_000 && !(counts.has('1') && counts.has('go'))) {
      const kind = await page.getAttribute('#message', 'data-kind');
      if (kind === 'countdown') counts.add((await page.textContent('#message-big')).trim());
      if (kind === 'go') counts.add('go');
      if (kind === 'countdown' && !counts.has('shot')) { await page.screenshot({ path: artifact('patient-countdown.png') }); counts.add('shot'); }
      await page.waitForTimeout(40);
    }
    assert.ok(['3', '2', '1', 'go'].every((c) => counts.has(c)), `3, 2, 1 and Go! shown (${[...counts]})`);
    assert.equal(await page.textContent('#progress-label'), 'Reach 1 of 2');

    // The room drawn while the hand moves.
    await midMovement(page, 0, 200);
    const pixels = await canvasPixels(page);
    assert.ok(pixels && pixels.colours > 20 && pixels.bright > 10, `the canvas has a picture (${JSON.stringify(pixels)})`);

    // The verdicts: the first reach is reached, the second falls short.
    await waitScreen(page, '"Well done"', () => window.__patientScreen.overlay === 'success', null, 30_000);
    assert.match(await page.textContent('#message-big'), /Well done!|Great reach!|Excellent!/);
    await waitScreen(page, '"Try again"', () => window.__patientScreen.overlay === 'retry'
      && document.querySelector('#message-big').textContent === 'Try again', null, 30_000);
    assert.deepEqual((await screen(page)).feedbacks, { success: 1, retry: 1 }, 'the first reach reached, the second short');
    await page.waitForTimeout(400); // the message's pop
    await page.screenshot({ path: artifact('patient-try-again.png') });
    await waitScreen(page, 'the end screen', () => window.__patientScreen.overlay === 'end', null, 10_000);
    assert.match(await page.textContent('#message-big'), /All done, Alex!/);
    assert.match(await page.textContent('#message-small'), /You reached 1 of 2 targets/);
    await page.waitForTimeout(400);
    await page.screenshot({ path: artifact('patient-end.png') });
    // The frames per second over 10 s, as the demo starts over (the room, the hand, the bead).
    const a = await page.evaluate(() => ({ r: window.__patientScreen.renders, t: performance.now() }));
    await page.waitForTimeout(10_000);
    const b = await page.evaluate(() => ({ r: window.__patientScreen.renders, t: performance.now(), ...window.__patientScreen }));
    const gl = await page.evaluate(() => {
      const g = document.createElement('canvas').getContext('webgl');
      const i = g?.getExtension('WEBGL_debug_renderer_info');
      return i ? g.getParameter(i.UNMASKED_RENDERER_WEBGL) : 'unknown';
    });
    const fps = ((b.r - a.r) * 1000) / (b.t - a.t);
    console.log(`patient screen: ${fps.toFixed(1)} fps over ${((b.t - a.t) / 1000).toFixed(1)} s at 1280x720 (last second ${b.fps} fps, drawing at ${b.renderScale.toFixed(2)}x the pixels; WebGL: ${gl})`);
    assert.match(await page.textContent('#fps'), /fps/, 'debug=1 shows the frames per second');
    assert.equal(await page.getAttribute('#sound', 'aria-pressed'), 'false', 'sound is off at first');
    await page.click('#sound');
    assert.equal(await page.getAttribute('#sound', 'aria-pressed'), 'true');
    assert.equal(await page.textContent('#sound'), 'Sound on');
    assert.equal((await screen(page)).sound, true);

    const seen = (await screen(page)).overlaysSeen;
    for (const k of ['waiting', 'rest', 'countdown', 'go', 'success', 'retry', 'end']) assert.ok(seen[k] >= 1, `the ${k} screen was shown (${JSON.stringify(seen)})`);
    assert.deepEqual(await page.evaluate(() => window.__cspViolations), [], 'no CSP violation');
    assert.deepEqual(watch.errors, [], 'no page errors');
    assert.deepEqual(watch.failed, [], 'no failed requests');
  } finally {
    await context.close();
  }
});

test('demo: the success screen, and a screenshot of each kind of exercise at 1920x1080', { timeout: 180_000 }, async () => {
  const shots = [
    ['point_to_point', 'patient-point-to-point.png', (p) => midMovement(p, 0, 500)],
    ['up_and_over', 'patient-up-and-over.png', (p) => midMovement(p, 0, 900)],
    ['fork', 'patient-fork.png', (p) => midMovement(p, 0, 1100)],
    ['superposition', 'patient-superposition.png', (p) => midMovement(p, 0, 1300)],
    ['intercept', 'patient-intercept.png', (p) => waitScreen(p, 'the ball in flight, on the screen', () => {
      const s = window.__patientScreen;
      return s.trial === 0 && s.ballScreen && s.ballScreen[1] > innerHeight * 0.12 && s.ballScreen[1] < innerHeight * 0.85;
    }, null, 30_000)],
  ];
  for (const [scene, file, when] of shots) {
    const { context, page, watch } = await open([1920, 1080], `?demo=1&scene=${scene}`);
    try {
      await when(page);
      await page.screenshot({ path: artifact(file) });
      const h = await screen(page);
      assert.ok(h.targets.length >= (scene === 'fork' ? 3 : 1), `${scene}: its targets drawn (${JSON.stringify(h.targets)})`);
      if (scene === 'point_to_point') {
        await waitScreen(page, '"Well done!"', () => window.__patientScreen.overlay === 'success', null, 20_000);
        assert.match(await page.textContent('#message-big'), /Well done!|Great reach!|Excellent!/);
        await page.waitForTimeout(400);
        await page.screenshot({ path: artifact('patient-success.png') });
        const text = await smallestText(page, MESSAGE_TEXT);
        assert.ok(text.min >= 32, `messages at least 32 px at 1920x1080 (${text.min} px: ${text.which})`);
      }
      assert.deepEqual(watch.errors, [], `${scene}: no page errors`);
    } finally {
      await context.close();
    }
  }
});

test('demo: a left-affected arm is mirrored, the keys send input frames, and stop on blur', { timeout: 90_000 }, async () => {
  const result = {};
  for (const side of ['right', 'left']) {
    const { context, page } = await open([1280, 720], `?demo=1&scene=point_to_point&side=${side}`);
    try {
      await waitScreen(page, 'the first rest', () => window.__patientScreen.state === 'running' && window.__patientScreen.targets.length > 0);
      const h = await screen(page);
      assert.equal(h.mirrored, side === 'left');
      // The first target is to the patient's right (robot y = +0.1).
      const t = h.targets.find((x) => x.p[1] > 0.05);
      assert.ok(t, `the target on the patient's right (${JSON.stringify(h.targets)})`);
      result[side] = { targetX: t.screen[0] };
      if (side === 'right') assert.ok(t.screen[0] > 640, `drawn right of the middle (${t.screen[0]} px)`);
      else assert.ok(t.screen[0] < 640, `mirrored: drawn left of the middle (${t.screen[0]} px)`);

      // The right arrow pushes to the screen's right: +y in the robot's frame, −y mirrored.
      const before = h.inputsSent;
      await page.keyboard.down('ArrowRight');
      await page.waitForTimeout(400);
      const held = await screen(page);
      await page.keyboard.up('ArrowRight');
      assert.ok(held.inputsSent - before >= 10, `input frames sent while the key is held (${held.inputsSent - before} in 0.4 s)`);
      assert.equal(held.inputSource, 'keys');
      assert.equal(Math.abs(held.lastForce[1]), 15, `a 15 N push (${held.lastForce})`);
      assert.equal(Math.sign(held.lastForce[1]), side === 'left' ? -1 : 1, `its direction in the robot's frame (${held.lastForce})`);
      await page.waitForTimeout(100);
      assert.deepEqual((await screen(page)).lastForce, [0, 0, 0], 'zero force when nothing is pressed');
      await page.keyboard.down('ArrowUp');
      await page.keyboard.down('KeyW');
      await page.waitForTimeout(150);
      const diag = (await screen(page)).lastForce;
      await page.keyboard.up('ArrowUp');
      await page.keyboard.up('KeyW');
      assert.ok(diag[0] > 10 && diag[2] > 10 && Math.abs(Math.hypot(...diag) - 15) < 0.05, `forward and up together: 15 N (${diag})`);

      // A pointer pressed on the room: a spring toward the pointer, at most 40 N.
      await page.mouse.move(1200, 360);
      await page.mouse.down();
      await page.waitForTimeout(150);
      const spring = await screen(page);
      await page.mouse.up();
      assert.equal(spring.inputSource, 'pointer');
      assert.ok(Math.hypot(...spring.lastForce) > 1 && Math.hypot(...spring.lastForce) <= 40.01, `a capped spring force (${spring.lastForce})`);
      assert.equal(Math.sign(spring.lastForce[1]), side === 'left' ? -1 : 1, `toward the pointer on the right (${spring.lastForce})`);

      // Blur: one zero, then nothing until the focus comes back.
      await page.evaluate(() => window.dispatchEvent(new Event('blur')));
      const blurred = (await screen(page)).inputsSent;
      await page.waitForTimeout(300);
      const after = await screen(page);
      assert.ok(after.inputsSent - blurred <= 1, `nothing sent while blurred (${after.inputsSent - blurred})`);
      assert.deepEqual(after.lastForce, [0, 0, 0]);
      await page.evaluate(() => window.dispatchEvent(new Event('focus')));
      await page.waitForTimeout(200);
      assert.ok((await screen(page)).inputsSent > after.inputsSent + 5, 'sending again with the focus back');
      if (side === 'left') await page.screenshot({ path: artifact('patient-mirrored.png') });
    } finally {
      await context.close();
    }
  }
  assert.ok(result.right.targetX > result.left.targetX);
});

test('sizes: 1920x1080, 1280x720 and a 768x1024 tablet; axe-core on the screen and the code form', { timeout: 120_000 }, async () => {
  const problems = [];
  for (const size of [[1920, 1080], [1280, 720], [768, 1024]]) {
    const { context, page } = await open(size, '?demo=1&scene=fork');
    try {
      await waitScreen(page, 'a rest or countdown', () => ['rest', 'countdown'].includes(window.__patientScreen.overlay));
      for (const o of await horizontalOverflow(page)) problems.push(`${size.join('x')}: wider than the screen: ${o}`);
      const text = await smallestText(page, MESSAGE_TEXT);
      if (text.min < 32) problems.push(`${size.join('x')}: text of ${text.min} px (${text.which})`);
      if (size[0] === 768) {
        await page.screenshot({ path: artifact('patient-tablet.png') });
        await midMovement(page, 0, 800);
        await page.screenshot({ path: artifact('patient-tablet-fork.png') });
        for (const o of await horizontalOverflow(page)) problems.push(`768x1024 moving: wider than the screen: ${o}`);
      }
      if (size[0] === 1280) for (const v of await axeViolations(page)) problems.push(`screen: ${v}`);
    } finally {
      await context.close();
    }
    const join = await open(size, '?code=ZZ');
    try {
      await waitScreen(join.page, 'the code form with its message', () => window.__patientScreen.mode === 'join' && !!window.__patientScreen.joinError);
      for (const o of await horizontalOverflow(join.page)) problems.push(`code form ${size.join('x')}: wider than the screen: ${o}`);
      const text = await smallestText(join.page, '#join-title, #join-error, #join-submit, .join-help, .code-box');
      if (text.min < 32) problems.push(`code form ${size.join('x')}: text of ${text.min} px (${text.which})`);
      if (size[0] === 768) await join.page.screenshot({ path: artifact('patient-join-tablet.png') });
      if (size[0] === 1280) for (const v of await axeViolations(join.page)) problems.push(`code form: ${v}`);
    } finally {
      await join.context.close();
    }
  }
  // prefers-reduced-motion: the messages do not pop.
  const context = await browser.newContext({ viewport: { width: 1280, height: 720 }, reducedMotion: 'reduce' });
  try {
    const page = await context.newPage();
    await page.goto(`${server.baseUrl}/patient?demo=1&scene=fork`);
    await waitScreen(page, 'the hello', () => window.__patientScreen.overlay === 'waiting');
    const anim = await page.evaluate(() => [document.querySelector('#message').classList.contains('pop'), getComputedStyle(document.querySelector('#message')).animationName]);
    if (anim[0] || anim[1] !== 'none') problems.push(`reduced motion: the message still animates (${anim})`);
  } finally {
    await context.close();
  }
  assert.deepEqual(problems, [], `layout and accessibility problems:\n  ${problems.join('\n  ')}`);
});

test('joining: the code form without a code, a refused code said in words', { timeout: 60_000 }, async () => {
  const { context, page, watch } = await open([1280, 720], '');
  try {
    await waitScreen(page, 'the code form', () => window.__patientScreen.mode === 'join');
    assert.equal(await page.textContent('#join-title'), 'Enter the code shown on the therapist’s screen');
    assert.equal(await page.locator('.code-box').count(), 6);
    assert.equal(await page.evaluate(() => document.activeElement?.id), 'code-0', 'the first box has the focus');
    await page.screenshot({ path: artifact('patient-join.png') });
    let exchanged = null;
    page.on('request', (r) => { if (r.url().endsWith('/api/displays/exchange')) exchanged = r.postDataJSON(); });
    // Typed one by one (lower case and all): the focus moves on, the sixth sends it.
    await page.keyboard.type('zz9zz9', { delay: 30 });
    await waitScreen(page, 'the refusal', () => !!window.__patientScreen.joinError);
    assert.deepEqual(exchanged, { code: 'ZZ9ZZ9' });
    assert.match(await page.textContent('#join-error'), /That code did not work/);
    assert.equal(await page.isVisible('#stage'), false);
    await page.screenshot({ path: artifact('patient-join-refused.png') });
    // Pasted whole.
    await page.evaluate(() => {
      const dt = new DataTransfer();
      dt.setData('text', 'ab-c 234');
      document.querySelector('#code-0').dispatchEvent(new ClipboardEvent('paste', { clipboardData: dt, bubbles: true, cancelable: true }));
    });
    await until('the pasted code sent', () => exchanged?.code === 'ABC234');
    await waitScreen(page, 'the refusal again', () => !!window.__patientScreen.joinError);
    assert.deepEqual(watch.errors, []);
  } finally {
    await context.close();
  }
});

// A plan of two reaches to the patient's right and left, as GET …/display would give it.
const FAKE_PLAN = {
  exercises: [{ kind: 'point_to_point', mode: 'active_assisted', start: [0, 0, 0], targets: [[0.13, 0.1, 0], [0.15, -0.06, 0]], rest_s: 4, duration_s: 1.5, repetitions: 1, return_to_start: false }],
};

/**
 * A stand-in for the server's patient-screen side, on an origin of its own: the page's files and
 * everything else come from the real server through it (with their headers, the CSP too), while
 * POST /api/displays/exchange, GET /api/sessions/41/display and the socket
 * /ws/sessions/41/patient are answered here. (The page's socket lives in a worker, which
 * Playwright's WebSocket routing does not reach.)
 */
async function fakeDisplayServer({ onExchange, onSocket }) {
  const require = createRequire(path.join(WEB, 'package.json'));
  const { WebSocketServer } = require('ws');
  const upstream = new URL(server.baseUrl);
  const sockets = new WebSocketServer({ noServer: true });
  const proxy = http.createServer((req, res) => {
    const json = (status, body, headers = {}) => {
      res.writeHead(status, { 'Content-Type': 'application/json', ...headers });
      res.end(JSON.stringify(body));
    };
    if (req.method === 'POST' && req.url === '/api/displays/exchange') {
      let body = '';
      req.on('data', (d) => { body += d; });
      req.on('end', () => {
        onExchange(`${req.method} exchange ${body}`);
        json(200, { session_id: 41, display_id: 'd1', websocket: '/ws/sessions/41/patient', expires_at: '2099-01-01T00:00:00Z', first_name: 'Maria' },
          { 'Set-Cookie': 'bead_display=t; Path=/; HttpOnly; SameSite=Strict' });
      });
      return;
    }
    if (req.method === 'GET' && req.url === '/api/sessions/41/display') {
      onExchange(`GET display${/bead_display=t/.test(req.headers.cookie || '') ? ' with the cookie' : ''}`);
      json(200, { session_id: 41, state: 'created', first_name: 'Maria', affected_side: 'left', plan: FAKE_PLAN, trials_total: 2, websocket: '/ws/sessions/41/patient' });
      return;
    }
    const up = http.request({ host: upstream.hostname, port: upstream.port, path: req.url, method: req.method, headers: { ...req.headers, host: upstream.host } }, (r) => {
      res.writeHead(r.statusCode, r.headers);
      r.pipe(res);
    });
    up.on('error', () => { res.writeHead(502); res.end(); });
    req.pipe(up);
  });
  proxy.on('upgrade', (req, socket, head) => {
    if (req.url !== '/ws/sessions/41/patient') { socket.destroy(); return; }
    sockets.handleUpgrade(req, socket, head, (ws) => onSocket(ws, req));
  });
  await new Promise((r) => proxy.listen(0, '127.0.0.1', r));
  return {
    url: `http://127.0.0.1:${proxy.address().port}`,
    close: () => new Promise((r) => { for (const c of sockets.clients) c.terminate(); proxy.closeAllConnections?.(); proxy.close(r); }),
  };
}

test('the API as the page uses it: exchange, display, the socket\'s frames, input and its errors, reconnect, pause, end', { timeout: 90_000 }, async () => {
  const requests = [];
  // The server's socket: hello, then a scripted session at 50 Hz (4 samples a frame).
  const inputs = [];
  let ws = null;
  let connections = 0;
  let cookieOnSocket = false;
  let state = 'created';
  let t = 0;
  let trial = -1;
  let done = 0;
  const send = (m) => { if (ws?.readyState === 1) ws.send(JSON.stringify(m)); };
  // The hello's movements as the real server lays the plan out (a session's `movements`).
  const admin = await apiAs(server.baseUrl, 'admin', server.adminPassword);
  const preview = await admin.post('/api/plans/preview', { plan: FAKE_PLAN, rate_hz: 10 });
  const movements = preview.movements.map(({ path, offered_paths, ball, height_m, ...m }) => m);
  const fake = await fakeDisplayServer({
    onExchange: (r) => requests.push(r),
    onSocket: (socket, req) => {
      ws = socket;
      connections++;
      cookieOnSocket ||= /bead_display=t/.test(req.headers.cookie || '');
      socket.on('message', (text) => {
        const m = JSON.parse(String(text));
        if (m.type !== 'input') return;
        inputs.push(m);
        if (inputs.length % 20 === 0) send({ type: 'error', code: 'invalid_field', message: 'this session\'s patient is simulated: input is taken only when its patient_model has "kind": "human"' });
      });
      send({ type: 'hello', session: { id: 41, state, t_s: t, trials_completed: done, trials_total: 2, plan: FAKE_PLAN, movements } });
    },
  });
  const context = await browser.newContext({ viewport: { width: 1280, height: 720 } });
  const page = await context.newPage();
  const watch = watchPage(page);
  const consoleLines = [];
  page.on('console', (m) => consoleLines.push(`${m.type()}: ${m.text()}`));
  const targets = FAKE_PLAN.exercises[0].targets;
  let phase = 'wait';
  let phaseT = 0;
  let hand = [0, 0, 0];
  const timer = setInterval(() => {
    if (!ws || ws.readyState !== 1) return;
    const frame = { type: 'telemetry', t_s: [], hand: [], bead: [], speed_m_per_s: [], force_n: [], trial_index: [] };
    const closing = [];
    for (let i = 0; i < 4; i++) {
      t += 0.005;
      if (state === 'running') phaseT += 0.005;
      if (phase === 'move') {
        const target = targets[trial];
        const from = trial === 0 ? [0, 0, 0] : targets[0];
        const u = Math.min(1, phaseT / 1.5);
        const f = u * u * u * (10 - 15 * u + 6 * u * u) * (trial === 1 ? 0.5 : 1);
        hand = from.map((v, k) => v + f * (target[k] - v));
      }
      frame.t_s.push(Number(t.toFixed(4))); frame.hand.push(hand); frame.bead.push(hand); frame.speed_m_per_s.push(0); frame.force_n.push([0, 0, 0]);
      frame.trial_index.push(phase === 'move' ? trial : -1);
      if (phase === 'rest' && phaseT >= 4) { phase = 'move'; phaseT = 0; trial++; }
      if (phase === 'move' && phaseT >= 1.8) {
        closing.push({ type: 'trial', trial: { index: trial, exercise: 0, kind: 'point_to_point', is_return: false, outcome: trial === 0 ? 'reached' : 'timed_out', start_s: t - 1.8, end_s: t } });
        done++;
        phase = 'rest'; phaseT = 0;
        break;
      }
    }
    send(frame);
    for (const m of closing) send(m);
  }, 20);
  const startRunning = () => { state = 'running'; phase = 'rest'; phaseT = 0; send({ type: 'state', state: 'running', t_s: t, active_s: 0 }); };

  try {
    await page.goto(`${fake.url}/patient?code=abc234&debug=1`);
    await waitScreen(page, 'the joined screen', () => window.__patientScreen.mode === 'live' && window.__patientScreen.socket === 'live');
    assert.deepEqual(requests.slice(0, 2), ['POST exchange {"code":"ABC234"}', 'GET display with the cookie']);
    assert.equal(cookieOnSocket, true, 'the socket carries the display cookie');
    assert.equal((await screen(page)).linkThread, 'worker', 'the link runs in a worker');
    assert.equal(new URL(page.url()).searchParams.has('code'), false, 'the used code leaves the address');
    assert.equal(new URL(page.url()).searchParams.get('debug'), '1');
    await waitScreen(page, 'the hello screen', () => window.__patientScreen.overlay === 'waiting');
    assert.equal(await page.textContent('#message-big'), 'Hello, Maria!');
    assert.equal(await page.textContent('#progress-label'), 'Reach 1 of 2');
    await page.waitForTimeout(300);
    assert.equal(inputs.length, 0, 'no input before the session runs');

    startRunning();
    await waitScreen(page, 'the rest before the first reach', () => window.__patientScreen.overlay === 'rest' && window.__patientScreen.state === 'running' && window.__patientScreen.targets.length > 0);
    const h = await screen(page);
    assert.equal(h.mirrored, true, 'affected_side left: mirrored');
    assert.ok(h.targets[0].screen[0] < 640, `the target on the patient's right drawn on the left (${JSON.stringify(h.targets)})`);
    await waitScreen(page, 'the countdown', () => window.__patientScreen.overlay === 'countdown');
    await waitScreen(page, 'Go!', () => window.__patientScreen.overlay === 'go');
    const n0 = inputs.length;
    await page.keyboard.down('ArrowLeft');
    await page.waitForTimeout(500);
    await page.keyboard.up('ArrowLeft');
    const pushed = inputs.slice(n0).filter((m) => m.force_n[1] !== 0);
    assert.ok(pushed.length >= 35, `the push sent at about 100 Hz (${pushed.length} frames in 0.5 s)`);
    assert.ok(pushed.every((m) => m.force_n[1] === 15 && m.force_n[0] === 0 && m.force_n[2] === 0), `left on a mirrored screen is +y for the robot (${pushed[0]?.force_n})`);
    await waitScreen(page, '"Well done!"', () => window.__patientScreen.lastFeedback === 'success', null, 10_000);
    assert.ok(inputs.every((m, i) => i === 0 || m.seq === inputs[i - 1].seq + 1), 'seq counts up by one');
    assert.ok(inputs.every((m) => m.type === 'input' && Array.isArray(m.force_n) && m.force_n.length === 3 && m.force_n.every(Number.isFinite)));
    assert.deepEqual(inputs.at(-1).force_n, [0, 0, 0], 'zero with nothing pressed');
    assert.ok((await screen(page)).serverErrors > 0, 'the server\'s error frames arrived');
    assert.doesNotMatch(await page.textContent('#stage'), /error|simulated|invalid/i, 'nothing of them on the screen');
    assert.ok(consoleLines.some((l) => /patient_model/.test(l)), 'the error logged to the console');

    // The socket drops: the page reconnects, the session goes on.
    const framesBefore = (await screen(page)).frames;
    const old = ws;
    ws = null;
    old.close();
    await until('the page to connect again', () => connections >= 2);
    await waitScreen(page, 'telemetry again', (n) => window.__patientScreen.socket === 'live' && window.__patientScreen.frames > n + 10, framesBefore, 10_000);
    await waitScreen(page, '"Try again"', () => window.__patientScreen.overlay === 'retry', null, 15_000);
    assert.equal(await page.textContent('#message-big'), 'Try again');
    await page.waitForTimeout(2000);

    // Another screen takes over the input: this one steps back, no reconnecting over it, until asked.
    const before = connections;
    send({ type: 'error', code: 'conflict', message: 'another patient screen took over this session\'s input; this one only watches' });
    ws.close();
    await waitScreen(page, 'the "shown on another screen" panel', () => !document.querySelector('#elsewhere').hidden);
    await page.waitForTimeout(1500);
    assert.equal(connections, before, 'no reconnection over the other screen');
    await page.screenshot({ path: artifact('patient-elsewhere.png') });
    await page.click('#show-here');
    await until('the page to connect again when asked', () => connections === before + 1);
    await waitScreen(page, 'live again', () => window.__patientScreen.socket === 'live' && document.querySelector('#elsewhere').hidden);

    // Blur: input stops with one zero.
    await page.evaluate(() => window.dispatchEvent(new Event('blur')));
    await page.waitForTimeout(100);
    const stopped = inputs.length;
    await page.waitForTimeout(300);
    assert.ok(inputs.length - stopped <= 1, `nothing sent while blurred (${inputs.length - stopped})`);
    await page.evaluate(() => window.dispatchEvent(new Event('focus')));

    state = 'paused';
    send({ type: 'state', state: 'paused', t_s: t, active_s: t });
    await waitScreen(page, 'the pause screen', () => window.__patientScreen.overlay === 'paused');
    assert.equal(await page.textContent('#message-big'), 'Paused');
    await page.waitForTimeout(400);
    await page.screenshot({ path: artifact('patient-paused.png') });
    state = 'stopped';
    send({ type: 'state', state: 'stopped', t_s: t, active_s: t });
    await waitScreen(page, 'the end screen', () => window.__patientScreen.overlay === 'end');
    assert.match(await page.textContent('#message-small'), /ended/);
    assert.deepEqual(watch.errors, [], 'no page errors');
  } finally {
    clearInterval(timer);
    await context.close();
    await fake.close();
  }
});

test('against the server: the code the therapist is given joins the screen and it shows the session', { timeout: 90_000 }, async (t) => {
  const admin = await apiAs(server.baseUrl, 'admin', server.adminPassword);
  const patient = await admin.post('/api/patients', { display_name: 'Maria Example', affected_side: 'left' });
  const { plan, patient_model: model } = await admin.get('/api/demo-plan');
  const session = await admin.post('/api/sessions', { patient_id: patient.id, plan, patient_model: model, pacing: 'realtime' });
  let issued;
  try {
    issued = await admin.post(`/api/sessions/${session.id}/displays`);
  } catch (err) {
    if (/→ 40[45]/.test(err.message)) { t.skip('this bead has no patient screens (POST /api/sessions/{id}/displays)'); return; }
    throw err;
  }
  const context = await browser.newContext({ viewport: { width: 1280, height: 720 } });
  const page = await context.newPage();
  const watch = watchPage(page);
  try {
    await page.goto(`${server.baseUrl}${issued.url || `/patient?code=${issued.code}`}`);
    await waitScreen(page, 'the joined screen', () => window.__patientScreen.mode === 'live' && window.__patientScreen.socket === 'live');
    await waitScreen(page, 'the hello screen', () => window.__patientScreen.overlay === 'waiting');
    assert.equal(await page.textContent('#message-big'), 'Hello, Maria!');
    assert.equal((await screen(page)).mirrored, true);
    await admin.post(`/api/sessions/${session.id}/start`);
    await waitScreen(page, 'telemetry', () => window.__patientScreen.frames > 25 && window.__patientScreen.state === 'running');
    await waitScreen(page, 'a reach reached', () => window.__patientScreen.feedbacks.success >= 1, null, 20_000);
    const before = (await screen(page)).inputsSent;
    await page.keyboard.down('ArrowUp');
    await page.waitForTimeout(400);
    await page.keyboard.up('ArrowUp');
    assert.ok((await screen(page)).inputsSent - before >= 10, 'input frames sent');
    await page.screenshot({ path: artifact('patient-live.png') });
    assert.doesNotMatch(await page.textContent('#stage'), /error|invalid|forbidden/i, 'no server error on the screen');
    await admin.post(`/api/sessions/${session.id}/stop`);
    await waitScreen(page, 'the end screen', () => window.__patientScreen.overlay === 'end', null, 10_000);
    assert.deepEqual(watch.errors, [], 'no page errors');
  } finally {
    await context.close();
  }
});
