// The dashboard's safety edges, tried as a therapist would meet them:
// - keys: Space on a focused button and Escape in a text field keep their own meaning; F9, the
//   E-STOP's key, works from anywhere (a text field too);
// - logging out while a session runs asks first, can stop it, and leaves nothing on screen that
//   looks as if it still controlled the robot;
// - the server gone (killed, as a crash would): the bar says at once that the E-STOP on screen
//   cannot work and the state is unknown; when the server is back the page reloads the session
//   by itself;
// - an e-stopped session goes on as a new session from the trial it stopped at ("Continue plan");
// - pause stops the session clock.
//   BEAD_BIN=build/bead BEAD_WEB=web BEAD_ARTIFACTS=/tmp/bead-art node --test tests/browser/safety_edges.test.mjs
// Screenshots: safety-*.png in $BEAD_ARTIFACTS.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';

import { startServer, launchBrowser, waitFor, waitState, hooks, logIn, apiAs, watchPage, artifact } from './lib/harness.mjs';

let server;
let browser;
let admin;
let patient;
let longPlan;

before(async () => {
  server = await startServer();
  browser = await launchBrowser();
  admin = await apiAs(server.baseUrl, 'admin', server.adminPassword);
  patient = await admin.post('/api/patients', { display_name: 'Edge Case' });
  longPlan = (await admin.get('/api/demo-plan')).plan;
  for (const e of longPlan.exercises) e.repetitions = 6; // long enough to stay running
});

after(async () => {
  if (browser) await browser.close().catch(() => {});
  if (server) await server.stop();
});

/** A realtime session of the long plan, opened in the page (logged in as admin) and running. */
async function runningSession(page, plan = longPlan) {
  const s = await admin.post('/api/sessions', { patient_id: patient.id, plan, pacing: 'realtime' });
  await page.goto(`${server.baseUrl}/#/sessions/${s.id}`);
  await waitState(page, 'created');
  await page.click('#start');
  await waitState(page, 'running');
  await waitFor(page, 'telemetry of the running session', () => window.__bead?.speedSamples > 10);
  return s.id;
}

async function withPage(name, fn) {
  const context = await browser.newContext({ viewport: { width: 1440, height: 900 } });
  const page = await context.newPage();
  const watched = watchPage(page);
  try {
    await page.goto(`${server.baseUrl}/`);
    await logIn(page, 'admin', server.adminPassword);
    await fn(page, watched);
  } catch (err) {
    await page.screenshot({ path: artifact(`safety-${name}-failure.png`), fullPage: true }).catch(() => {});
    err.message += `\n  screenshot: ${artifact(`safety-${name}-failure.png`)}\n  server log:\n${server.log()}`;
    throw err;
  } finally {
    await context.close();
  }
}

test('keys: Space and Escape keep their meaning; F9 is the E-STOP from anywhere', { timeout: 60_000 }, async () => {
  await withPage('keys', async (page) => {
    await runningSession(page);
    assert.match(await page.textContent('#estop'), /F9/, 'the E-STOP shows its key');
    // Space on the focused Pause button pauses (it is a button press, not an E-STOP)
    await page.focus('#pause');
    await page.keyboard.press('Space');
    await waitState(page, 'paused');
    await page.click('#resume');
    await waitState(page, 'running');
    // Escape in the search box clears the search; the session runs on
    await page.fill('#patient-search', 'Edge');
    await page.focus('#patient-search');
    await page.keyboard.press('Escape');
    await page.waitForTimeout(500);
    assert.equal((await hooks(page)).state, 'running', 'Escape in the search box left the session running');
    assert.equal((await hooks(page)).estopRequests, 0, 'no E-STOP was sent');
    // F9 while typing in the search box: the E-STOP
    await page.focus('#patient-search');
    await page.keyboard.type('Ca');
    await page.keyboard.press('F9');
    await waitState(page, 'aborted', 3000);
    assert.equal((await hooks(page)).estopRequests, 1);
  });
});

test('logout while a session runs: asked first; stop it, keep it, or stay', { timeout: 90_000 }, async () => {
  await withPage('logout', async (page) => {
    // Cancel: still logged in, still in control
    let id = await runningSession(page);
    await page.click('#logout');
    await page.waitForSelector('#logout-dialog', { state: 'visible' });
    assert.match(await page.textContent('#logout-dialog-text'), new RegExp(`Session #${id}.*running`), 'the dialog names the running session');
    await page.screenshot({ path: artifact('safety-logout-dialog.png') });
    await page.click('[data-testid="logout-cancel"]');
    await page.waitForSelector('#logout-dialog', { state: 'hidden' });
    assert.equal((await hooks(page)).user, 'admin', 'Cancel keeps the login');
    assert.equal(await page.isVisible('#estop'), true, 'and the E-STOP');

    // Stop and log out: the server stops it; nothing on screen pretends to control the robot
    await page.click('#logout');
    await page.click('[data-testid="logout-stop"]');
    await waitFor(page, 'the login page', () => window.__bead?.route === 'login');
    assert.equal((await admin.get(`/api/sessions/${id}`)).state, 'stopped', 'the session was stopped before the logout');
    assert.equal(await page.isVisible('#session-bar'), false, 'no session bar after the logout');
    assert.equal(await page.isVisible('#estop'), false, 'no E-STOP after the logout');
    assert.equal((await hooks(page)).sessionId, null, 'no open session');
    await page.screenshot({ path: artifact('safety-logout-after.png') });

    // Keep it running: logged out, the session runs on the server, the screen shows no control
    await logIn(page, 'admin', server.adminPassword);
    id = await runningSession(page);
    await page.click('#logout');
    await page.click('[data-testid="logout-leave"]');
    await waitFor(page, 'the login page', () => window.__bead?.route === 'login');
    assert.equal((await admin.get(`/api/sessions/${id}`)).state, 'running', 'kept running on the server');
    assert.equal(await page.isVisible('#session-bar'), false, 'no session bar after the logout');
    await admin.post(`/api/sessions/${id}/stop`);
  });
});

test('pause stops the session clock', { timeout: 60_000 }, async () => {
  await withPage('pause', async (page) => {
    const id = await runningSession(page);
    await page.click('#pause');
    await waitState(page, 'paused');
    await page.waitForTimeout(500); // the plan clock eases to a standstill
    const t0 = await page.textContent('#t-s');
    await page.waitForTimeout(1500);
    assert.equal(await page.textContent('#t-s'), t0, 'the session clock stands still while paused');
    await page.click('#resume');
    await waitState(page, 'running');
    await waitFor(page, 'the session clock running again', (t) => document.querySelector('#t-s').textContent !== t, t0);
    await admin.post(`/api/sessions/${id}/stop`);
  });
});

test('continue plan: an e-stopped session goes on from the trial it stopped at', { timeout: 90_000 }, async () => {
  await withPage('continue', async (page) => {
    const id = await runningSession(page);
    const total = (await admin.get(`/api/sessions/${id}`)).trials_total;
    await waitFor(page, 'two trials done', () => document.querySelectorAll('#trials-body tr').length >= 2, null, 20_000);
    await page.click('#estop');
    await waitState(page, 'aborted', 3000);
    const done = (await admin.get(`/api/sessions/${id}`)).trials_completed;
    assert.ok(done >= 2, `${done} trials done before the E-STOP`);
    await waitFor(page, 'the Continue plan button', () => !document.querySelector('#continue-box').hidden);
    assert.match(await page.textContent('#continue-plan'), new RegExp(`from trial ${done + 1}\\b`));
    await page.screenshot({ path: artifact('safety-continue.png') });
    await page.click('#continue-plan');
    await waitFor(page, 'the new session, created', (old) => window.__bead?.sessionId !== old && window.__bead?.state === 'created', id);
    const next = await admin.get(`/api/sessions/${(await hooks(page)).sessionId}`);
    assert.equal(next.patient_id, patient.id);
    assert.equal(next.plan.start_at_trial, done, 'the new session starts where the old one stopped');
    assert.equal(next.trials_total, total - done, 'with the trials that were left');
    assert.match(await page.textContent('#session-summary'), new RegExp(`continues the plan from its trial ${done + 1}`));
    await page.click('#start');
    await waitState(page, 'running');
    await admin.post(`/api/sessions/${next.id}/stop`);
  });
});

// Last: it kills the server (and restarts it on the same port and database).
test('the server gone: the E-STOP on screen is said not to work, the state is unknown; back, the page reloads', { timeout: 90_000 }, async () => {
  await withPage('unreachable', async (page, watched) => {
    const id = await runningSession(page);
    await server.kill();
    const killedAt = Date.now();
    await waitFor(page, 'the server banner', () => !document.querySelector('#server-banner').hidden, null, 3000);
    const after = Date.now() - killedAt;
    assert.ok(after < 1500, `the banner within about 1 s of the server going (${after} ms)`);
    assert.match(await page.textContent('#server-banner'), /cannot reach the Bead server.*E-STOP on this screen cannot work.*hardware stop/s);
    assert.equal(await page.getAttribute('#state', 'data-state'), 'unknown', 'the state badge says unknown');
    assert.equal(await page.textContent('#state'), 'Unknown');
    await page.waitForTimeout(1200);
    assert.equal(await page.getAttribute('#state', 'data-state'), 'unknown', 'still unknown, never Running');
    await page.screenshot({ path: artifact('safety-unreachable.png') });

    await server.restart();
    // The session was running when the server died: it is interrupted now, and the page says so
    // by itself, with no stale error text.
    await waitFor(page, 'the banner gone', () => document.querySelector('#server-banner').hidden, null, 8000);
    await waitState(page, 'interrupted', 8000);
    assert.equal(await page.isHidden('#command-error'), true, `no stale error (${await page.textContent('#command-error')})`);
    assert.equal((await admin.get(`/api/sessions/${id}`)).state, 'interrupted', 'as the server says');
    await page.screenshot({ path: artifact('safety-reconnected.png') });
    // The browser reports each refused reconnect while the server is down; nothing else.
    const unexpected = watched.errors.filter((e) => !/ERR_CONNECTION_REFUSED/.test(e));
    assert.deepEqual(unexpected, [], 'no errors in the page');
  });
});
